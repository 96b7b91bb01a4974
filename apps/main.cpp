// armxfer: train, evaluate and render PPO policies of planar arms (and, later, transfer them).
#include "cli.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

using namespace armxfer;

int main(int argc, char** argv) {
  CLI::App app{"armxfer: policy transfer between planar robot arms"};
  app.require_subcommand(1);
  cli::Args a;
  auto add_common = [&](CLI::App* c) {
    c->add_option("--arm", a.arm, "number of joints (2 to 7)")->check(CLI::Range(2, 7));
    c->add_option("--task", a.task, "reach or push")->check(CLI::IsMember({"reach", "push"}));
    c->add_option("--episodes", a.episodes, "evaluation episodes")->check(CLI::PositiveNumber);
    c->add_option("--eval-seed", a.eval_seed, "base seed of the evaluation episodes");
  };
  auto* train = app.add_subcommand("train", "train PPO on one arm and task");
  add_common(train);
  train->add_option("--steps", a.steps, "environment steps (default: ppo.total_timesteps)")->check(CLI::PositiveNumber);
  train->add_option("--seed", a.seed, "run seed");
  train->add_option("--out", a.out, "output directory (checkpoint.bin, curve.csv, progress.csv, eval.json, config.json)");
  train->add_option("--eval-every", a.eval_every, "evaluate every E environment steps")->check(CLI::PositiveNumber);
  train->add_option("--set", a.overrides, "override a parameter, e.g. --set ppo.learning_rate=3e-4 --set task.eps=0.03");
  train->add_flag("--quiet", a.quiet, "no progress line");
  auto* eval = app.add_subcommand("eval", "evaluate a checkpoint (deterministic policy)");
  add_common(eval);
  eval->add_option("--checkpoint", a.checkpoint, "checkpoint file")->required()->check(CLI::ExistingFile);
  auto* render = app.add_subcommand("render", "write an SVG episode of a checkpoint's policy");
  add_common(render);
  render->add_option("--checkpoint", a.checkpoint, "checkpoint file")->required()->check(CLI::ExistingFile);
  render->add_option("--out", a.out, "output .svg file or directory");
  CLI11_PARSE(app, argc, argv);
  const std::string cmd = app.get_subcommands().front()->get_name();
  try {
    switch (a.arm) {
      case 2: return cli::run_arm2(cmd, a);
      case 3: return cli::run_arm3(cmd, a);
      case 4: return cli::run_arm4(cmd, a);
      case 5: return cli::run_arm5(cmd, a);
      case 6: return cli::run_arm6(cmd, a);
      case 7: return cli::run_arm7(cmd, a);
    }
  } catch (const std::exception& e) {
    std::cerr << "armxfer " << cmd << ": error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
