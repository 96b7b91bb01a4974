// Writes the fuzz targets' seed corpora (tests/fuzz/corpus/NAME/): valid inputs of every loader,
// made with the library's own writers, plus a few hand-written ones. Rerun after a format change:
//   clang++-14 -std=c++20 -O1 -Iinclude -Iapps -I/usr/include/eigen3 tests/fuzz/make_seeds.cpp \
//     -o /tmp/make_seeds && /tmp/make_seeds tests/fuzz/corpus
#include "fuzz_targets.hpp"

#include <armxfer/env/scripted.hpp>
#include <armxfer/io/json.hpp>
#include <armxfer/rl/checkpoint.hpp>
#include <armxfer/transfer/aligned.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace armxfer;
using namespace armxfer::fuzz;

namespace {

void write(const fs::path& p, std::span<const std::byte> data) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
}
void write(const fs::path& p, std::string_view text) {
  write(p, std::span<const std::byte>(reinterpret_cast<const std::byte*>(text.data()), text.size()));
}

// The payload of the container file `file` (what the container-wrapped targets take).
Bytes payload_of(const fs::path& file) {
  const Bytes f = read_file_bytes(file);
  const ContainerView v = decode_container_any(f);
  return Bytes(v.payload.begin(), v.payload.end());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  const fs::path tmp = fs::temp_directory_path() / "armxfer-make-seeds";
  fs::create_directories(tmp);

  // checkpoint: a tiny PPO after one iteration.
  PPOConfig cfg;
  cfg.num_envs = 2;
  cfg.n_steps = 8;
  cfg.minibatch_size = 8;
  cfg.epochs = 1;
  cfg.total_timesteps = 16;
  PPO<CheckpointPolicy, CheckpointCritic> ppo(cfg);
  VecEnv<CheckpointEnv> env(cfg.num_envs);
  ppo.learn(env);
  save_checkpoint(tmp / "c.ckpt", ppo, env);
  write(out / "checkpoint" / "seed-after-one-iteration", payload_of(tmp / "c.ckpt"));
  write(out / "container" / "seed-checkpoint", read_file_bytes(tmp / "c.ckpt"));

  // dataset: two scripted episodes.
  ScriptedReach<PlanarArm<2>> p2;
  ScriptedReach<PlanarArm<3>> p3;
  const AlignedDataset<2, 3> d =
      record_aligned(p2, p3, Env<PlanarArm<2>, Task<Reach>>{}, Env<PlanarArm<3>, Task<Reach>>{}, 2, 5);
  save_dataset(d, tmp / "d.bin");
  write(out / "dataset" / "seed-two-episodes", payload_of(tmp / "d.bin"));
  write(out / "container" / "seed-dataset", read_file_bytes(tmp / "d.bin"));

  // mapping: an untrained one.
  const FuzzMapping m;
  m.save(tmp / "m.bin");
  write(out / "mapping" / "seed-untrained", payload_of(tmp / "m.bin"));

  // json: the settings as the program writes them, and every value type.
  write(out / "json" / "seed-ppo", to_json(PPOConfig{}));
  write(out / "json" / "seed-mapping", to_json(MappingConfig{}));
  write(out / "json" / "seed-values",
        R"({"n": null, "t": true, "i": -12, "x": 2.5e-3, "big": 18446744073709551615, "s": "a\"\u00e9\ud83d\ude00",)"
        R"( "a": [1, [2, {}], []], "o": {"learning_rate": 0.001, "epochs": 3}})");

  // csv: a learning curve as the study writes it.
  write(out / "csv" / "seed-curve",
        "timesteps,wall_seconds,eval/success_rate,eval/mean_return,eval/mean_final_distance,eval/mean_length\n"
        "0,0,0.1,-55.5,0.4,200\n4096,1.5,0.35,-40.25,0.25,180.5\n");

  // overrides: one per line, as --set takes them.
  write(out / "overrides" / "seed-each-kind",
        "study.seeds=2\nstudy.refine_action=false\nppo.learning_rate=3e-4\nppo.num_envs=4\n"
        "mapping.epochs=3\nmapping.seed=18446744073709551615\n");

  // env_step: a seed, then actions inside and outside the box.
  std::vector<float> actions{0, 0, 0.5f, -0.5f, 1, 1, 2, -3, 0.25f, 0.75f, -1, 0.1f, 1e30f, -1e-30f};
  write(out / "env_step" / "seed-actions",
        std::span<const std::byte>(reinterpret_cast<const std::byte*>(actions.data()), actions.size() * sizeof(float)));
  fs::remove_all(tmp);
  std::printf("make_seeds: corpora written to %s\n", out.string().c_str());
  return 0;
}
