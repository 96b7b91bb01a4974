// Must not compile: the encoder's latent (4) plus the task block (2) is not the task module's input size (7).
#include <armxfer/transfer/unn.hpp>

using namespace armxfer;

int main() {
  UnnNet<BasicMlp<float, Tanh, 2, 8, 4>, BasicMlp<float, Tanh, 7, 8, 4>, BasicMlp<float, Tanh, 6, 8, 2>, 2, 2> net;
  static_cast<void>(net);
}
