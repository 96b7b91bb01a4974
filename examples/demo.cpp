// The demo: scripted controllers on every task, a table of their results, and SVG pictures.
//
//   demo [--out DIR] [--episodes N]
//
// Runs ScriptedReach for 2-, 3- and 7-joint arms and ScriptedPush for 2- and 3-joint arms, each over
// N seeded episodes (seeds 0 .. N-1, default 1000), prints success rate, mean return, mean episode
// length and mean final distance, and writes one episode per task (seed 0) to DIR (default
// results/demo) as an animated SVG (<task>_animated.svg) and a strip of frames (<task>_strip.svg).
#include <armxfer/env/env.hpp>
#include <armxfer/env/render.hpp>
#include <armxfer/env/scripted.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>

namespace {

struct Summary {
  double success = 0, ret = 0, length = 0, final_distance = 0, seconds = 0;
};

template <class E, class P>
Summary evaluate(int episodes) {
  E env;
  P policy(env);
  Summary s;
  const auto t0 = std::chrono::steady_clock::now();
  for (int seed = 0; seed < episodes; ++seed) {
    typename E::Observation obs = env.reset(static_cast<std::uint64_t>(seed));
    policy.reset();
    for (;;) {
      const typename E::Result r = env.step(policy.act(obs));
      obs = r.observation;
      s.ret += r.reward;
      if (r.terminated || r.truncated) {
        s.success += r.terminated ? 1 : 0;
        s.length += env.steps();
        s.final_distance += r.distance;
        break;
      }
    }
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.success /= episodes;
  s.ret /= episodes;
  s.length /= episodes;
  s.final_distance /= episodes;
  return s;
}

template <class E, class P>
void render_episode(const std::filesystem::path& dir, const std::string& name, std::uint64_t seed) {
  E env;
  P policy(env);
  armxfer::EpisodeRecorder rec;
  typename E::Observation obs = env.reset(seed);
  rec.record(env);
  for (;;) {
    const typename E::Result r = env.step(policy.act(obs));
    obs = r.observation;
    rec.record(env);
    if (r.terminated || r.truncated) break;
  }
  armxfer::save_svg(dir / (name + "_animated.svg"), rec.animated_svg());
  armxfer::save_svg(dir / (name + "_strip.svg"), rec.strip_svg());
}

template <class E, class P>
void row(const char* task, int dof, int episodes, const std::filesystem::path& dir, const std::string& name) {
  const Summary s = evaluate<E, P>(episodes);
  std::printf("| %-5s | %3d | %7.1f%% | %8.3f | %8.1f | %10.4f | %7.2f |\n", task, dof, 100 * s.success, s.ret,
              s.length, s.final_distance, s.seconds);
  render_episode<E, P>(dir, name, 0);
}

[[noreturn]] void usage(int code) {
  std::printf("usage: demo [--out DIR] [--episodes N]\n"
              "  --out DIR       where the SVGs go (default results/demo; created if missing)\n"
              "  --episodes N    seeded episodes per task (default 1000)\n");
  std::exit(code);
}

}  // namespace

int main(int argc, char** argv) try {
  using namespace armxfer;
  std::filesystem::path out = "results/demo";
  int episodes = 1000;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "-h" || a == "--help") usage(0);
    if ((a == "--out" || a == "--episodes") && i + 1 >= argc) {
      std::fprintf(stderr, "demo: %s needs a value\n", argv[i]);
      usage(2);
    }
    if (a == "--out") {
      out = argv[++i];
    } else if (a == "--episodes") {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || n <= 0 || n > 100000000) {
        std::fprintf(stderr, "demo: --episodes = %s: must be a positive integer\n", argv[i]);
        return 2;
      }
      episodes = static_cast<int>(n);
    } else {
      std::fprintf(stderr, "demo: unknown argument %s\n", argv[i]);
      usage(2);
    }
  }
  std::filesystem::create_directories(out);

  const auto t0 = std::chrono::steady_clock::now();
  std::printf("Scripted controllers, %d seeded episodes per task (seeds 0..%d)\n\n", episodes, episodes - 1);
  std::printf("| task  | DoF | success  |  return  |  length  | final dist |   time  |\n");
  std::printf("|-------|-----|----------|----------|----------|------------|---------|\n");
  row<Env<PlanarArm<2>, Task<Reach>>, ScriptedReach<PlanarArm<2>>>("reach", 2, episodes, out, "reach_2dof");
  row<Env<PlanarArm<3>, Task<Reach>>, ScriptedReach<PlanarArm<3>>>("reach", 3, episodes, out, "reach_3dof");
  row<Env<PlanarArm<7>, Task<Reach>>, ScriptedReach<PlanarArm<7>>>("reach", 7, episodes, out, "reach_7dof");
  row<Env<PlanarArm<2>, Task<Push>>, ScriptedPush<PlanarArm<2>>>("push", 2, episodes, out, "push_2dof");
  row<Env<PlanarArm<3>, Task<Push>>, ScriptedPush<PlanarArm<3>>>("push", 3, episodes, out, "push_3dof");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\nreturn: mean undiscounted episode return; length: mean steps; final dist: mean task distance\n"
              "(Reach: end effector to target; Push: ball to target) at the last step, in reaches;\n"
              "time: seconds for the episodes.\n");
  std::printf("SVGs of seed 0 per task in %s (total %.2f s)\n", out.string().c_str(), seconds);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "demo: %s\n", e.what());
  return 1;
}
