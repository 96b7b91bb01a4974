#include <armxfer/nn/gradient_check.hpp>
#include <armxfer/rl/ppo.hpp>

#include <catch2/catch.hpp>

using namespace armxfer;

namespace {
using Actor = BasicMlp<double, Tanh, 3, 8, 2>;
using Critic = BasicMlp<double, Tanh, 3, 8, 1>;

struct Problem {
  Eigen::Matrix<double, 3, Eigen::Dynamic> obs;
  Eigen::Matrix<double, 2, Eigen::Dynamic> act;
  Eigen::Matrix<double, 1, Eigen::Dynamic> logp_old, adv, ret, val_old;
};

Problem make_problem(const Actor& actor, const Eigen::Vector2d& log_std, int m, Rng& rng) {
  Problem p;
  p.obs.resize(3, m);
  p.act.resize(2, m);
  p.logp_old.resize(1, m);
  p.adv.resize(1, m);
  p.ret.resize(1, m);
  p.val_old.resize(1, m);
  for (int i = 0; i < m; ++i) {
    for (int k = 0; k < 3; ++k) p.obs(k, i) = rng.normal();
    const Eigen::Vector2d mu = actor.forward(Eigen::Vector3d(p.obs.col(i)));
    for (int k = 0; k < 2; ++k) p.act(k, i) = mu[k] + std::exp(log_std[k]) * rng.normal();
    // Old log-probs near the current ones, so some ratios fall inside and some outside the clip range.
    p.logp_old[i] = gaussian_log_prob<double, 2>(p.act.col(i), mu, log_std) + 0.4 * rng.normal();
    p.adv[i] = rng.normal();
    p.ret[i] = rng.normal();
    p.val_old[i] = p.ret[i] + 0.3 * rng.normal();
  }
  return p;
}
}  // namespace

TEST_CASE("the PPO loss gradient matches finite differences (policy, log_std, value and entropy)", "[rl]") {
  for (bool clip_vloss : {false, true}) {
    Rng rng(clip_vloss ? 2 : 1);
    Actor actor(rng, std::sqrt(2.0), 0.5);
    Critic critic(rng, std::sqrt(2.0), 1.0);
    Eigen::Vector2d log_std(-0.3, 0.2);
    const int m = 16;
    const Problem p = make_problem(actor, log_std, m, rng);
    PPOConfig cfg;
    cfg.clip_vloss = clip_vloss;
    cfg.clip_coef = 0.2;
    cfg.ent_coef = 0.2;  // large, so that a wrong entropy gradient stands out in log_std's
    auto loss_of = [&](const Actor& a, const Critic& c, const Eigen::Vector2d& ls) {
      Actor a2 = a;
      Critic c2 = c;
      Eigen::Vector2d g = Eigen::Vector2d::Zero();
      Eigen::Matrix<double, 2, Eigen::Dynamic> dm;
      Eigen::Matrix<double, 1, Eigen::Dynamic> dv;
      const auto t = ppo_chunk_loss(a2, ls, g, c2, p.obs, p.act, p.logp_old, p.adv, p.ret, p.val_old, cfg, m, dm, dv);
      return (t.policy_loss + cfg.vf_coef * t.value_loss) / m + ppo_entropy_loss(ls, g, cfg.ent_coef);
    };
    // Analytic gradients.
    Actor a = actor;
    Critic c = critic;
    Eigen::Vector2d g_ls = Eigen::Vector2d::Zero();
    Eigen::Matrix<double, 2, Eigen::Dynamic> dm;
    Eigen::Matrix<double, 1, Eigen::Dynamic> dv;
    a.zero_grad();
    c.zero_grad();
    const auto terms = ppo_chunk_loss(a, log_std, g_ls, c, p.obs, p.act, p.logp_old, p.adv, p.ret, p.val_old, cfg, m, dm, dv);
    ppo_entropy_loss(log_std, g_ls, cfg.ent_coef);
    CHECK(terms.clipped > 0);  // the clipped branch is exercised
    CHECK(terms.clipped < m);

    const auto ra = check_gradient(
        [&](const Eigen::VectorXd& theta) {
          Actor x = actor;
          x.params() = theta;
          return loss_of(x, critic, log_std);
        },
        actor.params(), a.grads());
    INFO("actor worst " << ra.worst_index << " analytic " << ra.worst_analytic << " numeric " << ra.worst_numeric);
    CHECK(ra.max_rel_error < 1e-5);
    const auto rc = check_gradient(
        [&](const Eigen::VectorXd& theta) {
          Critic x = critic;
          x.params() = theta;
          return loss_of(actor, x, log_std);
        },
        critic.params(), c.grads());
    CHECK(rc.max_rel_error < 1e-5);
    const auto rl = check_gradient([&](const Eigen::VectorXd& theta) { return loss_of(actor, critic, theta); },
                                   Eigen::VectorXd(log_std), Eigen::VectorXd(g_ls));
    CHECK(rl.max_rel_error < 1e-5);
  }
}

TEST_CASE("the clipped surrogate is the pessimistic bound, min(r A, clip(r, 1 - eps, 1 + eps) A)", "[rl]") {
  // One sample at a time, with the old log-probability set so that the ratio is exactly r.
  Rng rng(3);
  Actor actor(rng, std::sqrt(2.0), 0.5);
  Critic critic(rng, std::sqrt(2.0), 1.0);
  const Eigen::Vector2d log_std(-0.3, 0.2);
  const Eigen::Vector3d obs(0.2, -0.4, 0.7);
  const Eigen::Vector2d mu = actor.forward(obs), act = mu + Eigen::Vector2d(0.3, -0.1);
  const double logp = gaussian_log_prob<double, 2>(act, mu, log_std);
  PPOConfig cfg;
  cfg.clip_coef = 0.2;
  struct Case {
    double ratio, adv, loss;
    bool clipped_branch;  // the constant clip(r) A term is the max, so no gradient
  };
  // L = max(-A r, -A clip(r)): the bound that is worse for the policy.
  for (const Case c : {Case{1.5, 1.0, -1.2, true}, Case{1.5, -1.0, 1.5, false}, Case{0.5, 1.0, -0.5, false},
                       Case{0.5, -1.0, 0.8, true}, Case{1.1, 1.0, -1.1, false}, Case{0.9, -1.0, 0.9, false}}) {
    Eigen::Matrix<double, 1, Eigen::Dynamic> logp_old(1, 1), adv(1, 1), ret(1, 1), val_old(1, 1);
    logp_old[0] = logp - std::log(c.ratio);
    adv[0] = c.adv;
    ret[0] = 0;
    val_old[0] = 0;
    Actor a = actor;
    Critic cr = critic;
    a.zero_grad();
    cr.zero_grad();
    Eigen::Vector2d g_ls = Eigen::Vector2d::Zero();
    Eigen::Matrix<double, 2, Eigen::Dynamic> dm;
    Eigen::Matrix<double, 1, Eigen::Dynamic> dv;
    const Eigen::Matrix<double, 3, Eigen::Dynamic> o = obs;
    const Eigen::Matrix<double, 2, Eigen::Dynamic> ac = act;
    const auto t = ppo_chunk_loss(a, log_std, g_ls, cr, o, ac, logp_old, adv, ret, val_old, cfg, 1, dm, dv);
    INFO("ratio " << c.ratio << " advantage " << c.adv);
    CHECK(t.policy_loss == Approx(c.loss).margin(1e-12));
    CHECK(t.clipped == (std::abs(c.ratio - 1) > cfg.clip_coef ? 1 : 0));
    CHECK(t.approx_kl == Approx((c.ratio - 1) - std::log(c.ratio)).margin(1e-12));
    if (c.clipped_branch) CHECK(dm.norm() == 0.0);
    else CHECK(dm.norm() > 0.0);
  }
}

TEST_CASE("GAE: terminated episodes do not bootstrap, the last step does", "[rl]") {
  // One environment, three steps: r = 1, 1, 1; V = 0.5 everywhere; episode ends (done) at t = 1.
  Eigen::VectorXf rew(3), val(3), adv(3), ret(3), last(1);
  rew << 1, 1, 1;
  val << 0.5f, 0.5f, 0.5f;
  last << 2.0f;
  Eigen::Array<std::uint8_t, Eigen::Dynamic, 1> done(3);
  done << 0, 1, 0;
  const float g = 0.9f, l = 0.8f;
  compute_gae<float>(3, 1, rew, val, done, last, g, l, adv, ret);
  const float d2 = 1 + g * 2.0f - 0.5f;  // bootstraps from last_values
  const float d1 = 1 - 0.5f;             // no bootstrap across the episode end
  const float d0 = 1 + g * 0.5f - 0.5f;
  CHECK(adv[2] == Approx(d2));
  CHECK(adv[1] == Approx(d1));
  CHECK(adv[0] == Approx(d0 + g * l * d1));
  CHECK(ret[0] == Approx(adv[0] + 0.5f));
}

TEST_CASE("PPOConfig validation names the field", "[rl]") {
  PPOConfig c;
  c.learning_rate = -1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ppo.learning_rate") && Catch::Contains("-1"));
  c = {};
  c.minibatch_size = 1000;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ppo.minibatch_size") && Catch::Contains("divide"));
  c = {};
  c.gamma = 1.5;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ppo.gamma"));
  c = {};
  c.grad_chunks = 3;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ppo.grad_chunks"));
  // Sizes that would allocate without bound (a checkpoint's config builds its VecEnv).
  c = {};
  c.num_envs = PPOConfig::max_num_envs + 1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ppo.num_envs") && Catch::Contains("65537"));
  c = {};
  c.n_steps = PPOConfig::max_n_steps + 1;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ppo.n_steps") && Catch::Contains("1048577"));
  c = {};
  c.num_envs = 1 << 12;
  c.n_steps = 1 << 13;
  c.minibatch_size = 1 << 12;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("ppo.n_steps") && Catch::Contains("33554432"));
  c.n_steps = 1 << 12;
  CHECK_NOTHROW(c.validate());
  CHECK_NOTHROW(PPOConfig{}.validate());
}
