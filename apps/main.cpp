// armxfer: train, evaluate and render PPO policies of planar arms; record aligned trajectories,
// fit mappings, evaluate transferred policies, and run the whole transfer study.
#include "cli.hpp"
#include "pair.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

using namespace armxfer;

#define ARMXFER_PAIR(n, m) int armxfer_run_pair_##n##_##m(const std::string&, const cli::PairArgs&);
#include "pairs.inc"
#undef ARMXFER_PAIR

namespace {

int dispatch_pair(const std::string& cmd, const cli::PairArgs& a) {
#define ARMXFER_PAIR(n, m) \
  if (a.source == n && a.target == m) return armxfer_run_pair_##n##_##m(cmd, a);
#include "pairs.inc"
#undef ARMXFER_PAIR
  std::string have;
#define ARMXFER_PAIR(n, m) have += " " #n ":" #m;
#include "pairs.inc"
#undef ARMXFER_PAIR
  throw std::invalid_argument(concat("--source ", a.source, " --target ", a.target,
                                     ": this build has the two-arm commands for source:target pairs", have,
                                     " (configure with -DARMXFER_CLI_PAIRS=\"", a.source, ":", a.target,
                                     ";...\" or -DARMXFER_CLI_ALL_PAIRS=ON)"));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"armxfer: policy transfer between planar robot arms"};
  app.require_subcommand(1);
  cli::Args a;
  cli::PairArgs p;
  auto add_common = [&](CLI::App* c) {
    c->add_option("--arm", a.arm, "number of joints (2 to 7)")->check(CLI::Range(2, 7));
    c->add_option("--task", a.task, "reach or push")->check(CLI::IsMember({"reach", "push"}));
    c->add_option("--episodes", a.episodes, "evaluation episodes")->check(CLI::PositiveNumber);
    c->add_option("--eval-seed", a.eval_seed, "base seed of the evaluation episodes");
  };
  auto add_pair = [&](CLI::App* c) {
    c->add_option("--source", p.source, "source arm joints (2 to 7)")->check(CLI::Range(2, 7));
    c->add_option("--target", p.target, "target arm joints (2 to 7)")->check(CLI::Range(2, 7));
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

  auto* study = app.add_subcommand("study", "the transfer study, end to end (cached stages, report in results/<name>/)");
  add_pair(study);
  study->add_flag("--quick", p.study.quick, "small budgets (about 2 minutes): checks the pipeline");
  study->add_option("--name", p.study.name, "results/<name>/ (default: default, or quick with --quick)");
  study->add_option("--out", p.study.out, "results root directory");
  study->add_option("--set", p.study.overrides, "override, e.g. --set study.seeds=3 --set ppo.learning_rate=3e-4 --set study.mapping_epochs=20");
  study->add_flag("--quiet", p.study.quiet, "no progress line");
  study->add_flag("--plan", p.study.plan,
                  "print the plan and exit, running and writing nothing: a '#' summary line; 'stage NAME KEY cached|run "
                  "AFTER' per stage (KEY: the hash in its folder name stages/NAME-KEY; AFTER: the stages it waits for, "
                  "comma-separated, or -); then 'set KEY=VALUE' for every key --set accepts, with the value the study uses");
  auto* rec = app.add_subcommand("record", "record aligned Reach trajectories of two trained policies");
  add_pair(rec);
  rec->add_option("--source-checkpoint", p.source_checkpoint, "source-arm Reach checkpoint")->required()->check(CLI::ExistingFile);
  rec->add_option("--target-checkpoint", p.target_checkpoint, "target-arm Reach checkpoint")->required()->check(CLI::ExistingFile);
  rec->add_option("--episodes", p.episodes, "episodes")->check(CLI::PositiveNumber);
  rec->add_option("--seed", p.seed, "base seed of the episodes");
  rec->add_option("--out", p.out, "dataset file")->required();
  rec->add_option("--csv", p.csv, "also export the pairs as CSV");
  auto* fit = app.add_subcommand("fit-mapping", "fit a learned Mapping on an aligned dataset");
  add_pair(fit);
  fit->add_option("--dataset", p.dataset, "dataset file (from record)")->required()->check(CLI::ExistingFile);
  fit->add_option("--align", p.align, "time, dtw or nearest")->check(CLI::IsMember({"time", "dtw", "nearest"}));
  fit->add_option("--preset", p.preset,
                  "settings before --set: kinematic (the best the study measured; the default) or pair-cycle "
                  "(the source report's pair and cycle losses)")
      ->check(CLI::IsMember({"kinematic", "pair-cycle"}));
  fit->add_option("--seed", p.seed, "seed of initialisation, split and shuffling");
  fit->add_option("--set", p.overrides, "override, e.g. --set mapping.w_kinematic=100 --set mapping.epochs=100");
  fit->add_option("--out", p.out, "mapping file")->required();
  auto* xe = app.add_subcommand("transfer-eval", "zero-shot evaluation of a source policy on the target arm");
  add_pair(xe);
  xe->add_option("--task", p.task, "reach or push")->check(CLI::IsMember({"reach", "push"}));
  xe->add_option("--checkpoint", p.checkpoint, "source-arm checkpoint")->required()->check(CLI::ExistingFile);
  xe->add_option("--mapping", p.mapping, "mapping file, or analytic, or naive");
  xe->add_option("--episodes", p.episodes, "evaluation episodes")->check(CLI::PositiveNumber);
  xe->add_option("--eval-seed", p.eval_seed, "base seed of the evaluation episodes");
  xe->add_option("--set", p.overrides, "the target arm of analytic or naive, e.g. --set arm.target.lengths=0.4,0.3,0.3");
  CLI11_PARSE(app, argc, argv);
  const std::string cmd = app.get_subcommands().front()->get_name();
  try {
    if (cmd == "study" || cmd == "record" || cmd == "fit-mapping" || cmd == "transfer-eval") {
      if (cmd == "study" && p.study.quick && study->count("--name") == 0) p.study.name = "quick";
      if (p.source == p.target)
        throw std::invalid_argument(concat("--source ", p.source, " --target ", p.target, ": the arms must differ"));
      return dispatch_pair(cmd, p);
    }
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
