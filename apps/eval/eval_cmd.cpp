// `motionflow eval`: the paper's experiments on any demonstrations in the CSV format.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "common/command.hpp"
#include "eval/eval.hpp"

namespace mf::apps {

void register_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* c = app.add_subcommand(
      "eval", "Reproduce the paper's experiments: train on TRAIN, predict the robot trajectory of every TEST demo at "
              "observation ratios 0.2..1.0 with IAAL (default and paper variants) and MIP, obstacle and "
              "intention-switch experiments; tables, CSV files and plots in --out");
  c->add_option("--train", o->train, "Training demonstrations CSV")->required();
  c->add_option("--test", o->test, "Test demonstrations CSV")->required();
  c->add_option("--out", o->out, "Output folder")->required();
  c->add_option("--clusters,-k", o->clusters, "Number of clusters (IAAL) and mixture components (MIP)")->capture_default_str();
  c->add_option("--arm", o->arm, "Robot arm: baxter | manipulator-x | cartesian")
      ->check(CLI::IsMember({"baxter", "manipulator-x", "cartesian"}))
      ->capture_default_str();
  c->add_option("--seed", o->seed, "Seed (clustering, sampling)")->capture_default_str();
  c->add_option("--model", o->model, "Use this model file (sbc preset, double) instead of training one");
  c->add_option("--ratios", o->ratios, "Observation ratios")->delimiter(',')->capture_default_str();
  c->add_option("--obstacle-runs", o->obstacle_runs, "Runs of the obstacle experiment")->capture_default_str();
  c->add_option("--obstacle-radius", o->obstacle_radius, "Obstacle sphere radius (m)")->capture_default_str();
  c->add_option("--replan-period", o->replan_period, "Replanning period of the intention-switch experiment (s)")
      ->capture_default_str();
  c->add_option("--mip-folds", o->mip_folds, "Cross-validation folds for tuning MIP")->capture_default_str();
  c->add_flag("--no-mip-tuning", [o](std::int64_t) { o->mip_tune = false; }, "Keep MIP at its defaults");
  c->add_flag("--no-plots", [o](std::int64_t) { o->plots = false; }, "Write CSV files only");
  c->add_flag("--no-ablation", [o](std::int64_t) { o->ablation = false; }, "Skip the ablation variants");
  c->add_flag("-q,--quiet", *quiet, "No progress lines");
  c->callback([o, quiet] {
    for (double r : o->ratios)
      if (!(r > 0.0 && r <= 1.0)) throw OptionError("--ratios", "every ratio must be in (0, 1]");
    if (o->clusters < 1) throw OptionError("--clusters", "must be at least 1");
    if (!*quiet) o->log = [](const std::string& s) { std::printf("%s\n", s.c_str()), std::fflush(stdout); };
    run_eval(*o);
  });
}

}  // namespace mf::apps
