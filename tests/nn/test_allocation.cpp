#include "nn_test_support.hpp"

#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/mlp.hpp>
#include <catch2/catch.hpp>

using namespace armxfer;
using armxfer_test::NoMallocScope;

TEST_CASE("The allocation guard detects an Eigen heap allocation", "[nn][alloc]") {
  long count = 0;
  {
    const NoMallocScope guard;
    Eigen::VectorXf v(100);  // allocates
    v.setZero();
    count = guard.allocations();
  }
  CHECK(count == 1);
}

TEMPLATE_TEST_CASE("Steady-state forward, backward, backward_input, backward_params and Adam do not allocate", "[nn][alloc]",
                   (Mlp<4, 64, 64, 2>), (BasicMlp<double, Relu, 5, 300, 1>)) {
  using Net = TestType;
  using Scalar = typename Net::Scalar;
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Rng rng(111);
  Net net(rng);
  Adam<Scalar> adam(Net::num_params);
  const Index batch = GENERATE(1, 64, 1024, 4096);
  CAPTURE(batch);
  const Mat x = Mat::Random(Net::in_dim, batch);
  const Batch<Scalar, Net::in_dim> x_row = x;  // row-major, as environments store batches
  const Mat d = Mat::Random(Net::out_dim, batch);
  const typename Net::Input one = x.col(0);

  net.forward(x);  // the first pass at this batch size sizes the workspace
  net.backward(d);
  long allocations = 0;
  Scalar checksum = 0;
  {
    const NoMallocScope guard;
    for (int it = 0; it < 2; ++it) {
      net.zero_grad();
      checksum += net.forward(x).sum();
      checksum += net.forward(x_row).sum();
      checksum += net.backward(d).sum();
      checksum += net.backward_input(d).sum();
      net.backward_params(d);
      checksum += net.forward(one).sum();
      clip_grad_norm(net.grads(), 1.0);
      adam.step(net.params(), net.grads());
    }
    allocations = guard.allocations();
  }
  CHECK(allocations == 0);
  CHECK(std::isfinite(static_cast<double>(checksum)));
}
