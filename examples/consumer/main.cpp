// A downstream program: includes armxfer's public headers, computes something, prints it.
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>

#include <cstdio>

int main() {
  // A seeded stream: the same seed replays the same draws.
  armxfer::Rng rng(armxfer::derive_seed(42, 0));
  armxfer::Rng replay = rng;

  // A batch of 2-vectors, one column per sample, filled with uniform draws in [-pi, pi).
  constexpr armxfer::Index samples = 8;
  armxfer::Batch<double, 2> batch(2, samples);
  for (armxfer::Index j = 0; j < samples; ++j) {
    for (armxfer::Index i = 0; i < 2; ++i) {
      batch(i, j) = rng.uniform(-armxfer::pi_v<double>, armxfer::pi_v<double>);
    }
  }
  const armxfer::Vector<double, 2> mean = batch.rowwise().mean();

  bool replayed = true;
  for (armxfer::Index j = 0; j < samples; ++j) {
    for (armxfer::Index i = 0; i < 2; ++i) {
      replayed = replayed && replay.uniform(-armxfer::pi_v<double>, armxfer::pi_v<double>) == batch(i, j);
    }
  }
  const bool in_range = (batch.array().abs() <= armxfer::pi_v<double>).all();

  std::printf("armxfer consumer: mean of %d uniform 2-vectors = (%.6f, %.6f)\n", static_cast<int>(samples),
              mean(0), mean(1));
  std::printf("armxfer consumer: replay %s, range %s\n", replayed ? "ok" : "FAILED", in_range ? "ok" : "FAILED");
  return replayed && in_range ? 0 : 1;
}
