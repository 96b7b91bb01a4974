// The shortest armxfer program: a 3-joint arm reaching for a target, stepped with a constant action.
#include <armxfer/env/env.hpp>

#include <cstdio>

int main() {
  using Env = armxfer::Env<armxfer::PlanarArm<3>, armxfer::Task<armxfer::Reach>>;
  Env env;                         // equal links of total reach 1, default Reach parameters
  Env::Observation obs = env.reset(/*seed=*/42);
  const Env::Action action(0.5f, -0.2f, 0.1f);  // in [-1, 1]^3, scaled by dq_max = 0.1 rad

  float total = 0;
  for (int t = 1; t <= 10; ++t) {
    const Env::Result r = env.step(action);
    obs = r.observation;
    total += r.reward;
    std::printf("step %2d  reward %+.4f  distance %.4f%s\n", t, r.reward, r.distance,
                r.terminated ? "  (reached)" : "");
    if (r.terminated || r.truncated) break;
  }
  std::printf("return over the steps: %+.4f; last observation: q/pi = (%.3f, %.3f, %.3f), "
              "(target - ee)/R = (%.3f, %.3f)\n",
              total, obs[0], obs[1], obs[2], obs[3], obs[4]);
}
