// Must not compile: a UNN for a 2-joint arm whose decoder outputs 3 joint increments.
#include <armxfer/transfer/unn.hpp>

using namespace armxfer;

int main() {
  UnnNet<BasicMlp<float, Tanh, 2, 8, 4>, BasicMlp<float, Tanh, 6, 8, 4>, BasicMlp<float, Tanh, 6, 8, 3>, 2, 2> net;
  static_cast<void>(net);
}
