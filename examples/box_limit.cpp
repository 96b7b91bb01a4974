// How often a 3-link arm cannot follow a 2-link arm's end-effector displacement within its own
// action box, whatever it does with its redundant joint: the bound on `refine_action`.
//
//   box_limit [--samples K] [--seed S]
//
// Both arms are the study's (`PlanarArm<N>::uniform()`, reach 1). For K target poses drawn
// uniformly in [-pi, pi]^3 the source arm is put at the same end effector (closed-form IK, elbow
// positive), and a source action is drawn, uniformly in [-1, 1]^2 for half of the samples and at
// a corner of the box for the other half (a saturated policy). The target action that moves the
// end effector the same way (to first order) is the minimum-norm `J_d^+ J_s a` plus any multiple
// of `J_d`'s null vector; `kinematics::null_space_box_fit` picks the multiple. The program prints how
// often the minimum-norm action leaves [-1, 1]^3, how often no action of the line fits, and the
// mean fraction of the displacement that the box scaling then gives up, for both.
#include <armxfer/armxfer.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

int main(int argc, char** argv) try {
  using namespace armxfer;
  long samples = 200000;
  std::uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--samples") samples = std::stol(argv[i + 1]);
    else if (key == "--seed") seed = std::stoull(argv[i + 1]);
    else throw std::invalid_argument("unknown option " + key + " (use --samples K, --seed S)");
  }
  require(samples >= 1, "--samples", samples, "must be >= 1");
  const auto src = PlanarArm<2, double>::uniform();
  const auto dst = PlanarArm<3, double>::uniform();
  const double pi = pi_v<double>;
  Rng rng(seed);
  long out_min_norm = 0, out_best = 0;
  double lost_min_norm = 0, lost_best = 0;
  const Vector<double, 3> ones = Vector<double, 3>::Ones();
  for (long k = 0; k < samples; ++k) {
    const Vector<double, 3> q(rng.uniform(-pi, pi), rng.uniform(-pi, pi), rng.uniform(-pi, pi));
    const Vector<double, 2> qs = src.inverse_kinematics(dst.end_effector(q), Elbow::positive).q;
    Vector<double, 2> a(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    if (k % 2 == 1) a = a.array().sign().matrix();
    const Eigen::Matrix<double, 2, 3> J = dst.jacobian(q);
    const Vector<double, 3> p = kinematics::damped_pseudo_inverse<double, 3>(J, dst.reach()) * (src.jacobian(qs) * a);
    const auto step = kinematics::null_space_box_fit<double, 3>(J, ones, dst.reach(), p, -ones, ones);
    const double m_min = p.cwiseAbs().maxCoeff(), m_best = (step.G * p + step.c).cwiseAbs().maxCoeff();
    if (m_min > 1) ++out_min_norm, lost_min_norm += 1 - 1 / m_min;
    if (m_best > 1) ++out_best, lost_best += 1 - 1 / m_best;
  }
  std::printf("%ld samples: minimum-norm action outside the box %.3f (displacement lost %.3f on the mean);"
              " no action of the null line inside %.3f (lost %.3f)\n",
              samples, double(out_min_norm) / double(samples), lost_min_norm / double(samples),
              double(out_best) / double(samples), lost_best / double(samples));
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "box_limit: %s\n", e.what());
  return 1;
}
