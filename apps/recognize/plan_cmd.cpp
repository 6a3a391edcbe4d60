// `motionflow plan MODEL DEMOS.csv [--ratio 0.6] [--seed 1] [--reward-weight W] [-o OUT.csv] [-q]`: one plan per demo
// with the core's Recognizer, Predictor and Planner, the model loaded exactly as the controller
// loads it (mf::port::load_model_file: mmap + core validation). Each demo is observed up to the
// ratio, then the partner's motion is predicted and one plan made from the chain's rest posture
// with the seed and reward weight (default: the model's) (recognize/plan_golden.hpp; the plan goldens under fixtures/golden/ are its
// output). Writes every plan value with round-trip precision and prints the plan statuses.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/command.hpp"
#include "common/demos_csv.hpp"
#include "common/model_io.hpp"
#include "motionflow/config.hpp"
#include "motionflow/port/model_file.hpp"
#include "recognize/model_config.hpp"
#include "recognize/plan_golden.hpp"

namespace mf::apps {
namespace {

constexpr const char* kCommand = "plan";  // its refusals: "motionflow plan: error: ...", exit 2

struct PlanArgs {
  std::string model, demos, out;
  double ratio = kPlanGoldenRatio;
  std::uint64_t seed = kPlanGoldenSeed;
  double reward_weight = -1;  // < 0: the model's trained weight
  bool quiet = false;
};

template <class Cfg>
std::vector<PlanRow> run_model(const PlanArgs& a, const DemoSet& set, const char* preset, int* joints) {
  port::ModelFile file;
  auto model = std::make_unique<Model<Cfg>>();
  std::string err;
  if (!port::load_model_file<Cfg>(a.model, &file, model.get(), &err)) throw Error(err, 2, kCommand);
  if (!model->has_planning)
    throw Error(a.model + ": the model has no planning sections (trained without planning): nothing to plan with", 2, kCommand);
  PlanWorkspace<Cfg> w;
  if (!w.bind(*model)) throw Error(a.model + ": the recognizer, predictor or planner refuses the model", 2, kCommand);
  *joints = w.planner->chain().joints();
  if (!a.quiet)
    std::fprintf(stderr, "motionflow plan: %s (preset %s, %s, %d joints, %d steps, id %016llx), %zu demos at ratio %g, seed %llu, "
                 "reward weight %g%s\n",
                 a.model.c_str(), preset, sizeof(typename Cfg::Scalar) == 8 ? "double" : "float", *joints, Cfg::kSteps,
                 static_cast<unsigned long long>(model->id), set.demos.size(), a.ratio,
                 static_cast<unsigned long long>(a.seed),
                 a.reward_weight < 0 ? static_cast<double>(model->reward_weight) : a.reward_weight,
                 a.reward_weight < 0 ? " (the model's)" : "");
  std::vector<PlanRow> rows;
  for (const Demo& d : set.demos) rows.push_back(plan_demo(w, d, a.ratio, a.seed, a.reward_weight));
  return rows;
}

void run(const PlanArgs& a) {
  if (!(a.ratio > 0.0 && a.ratio <= 1.0)) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", a.ratio);
    throw Error(std::string("--ratio: must be in (0, 1], got ") + got, 2, kCommand);
  }
  if (!(std::isfinite(a.reward_weight) && a.reward_weight <= 1.0)) {  // the planner's range
    char got[32];
    std::snprintf(got, sizeof got, "%g", a.reward_weight);
    throw Error(std::string("--reward-weight: must be in [0, 1] (negative: the model's weight), got ") + got, 2, kCommand);
  }
  const DemoSet set = read_demos_csv(a.demos, ReadOptions{false, 1});
  std::vector<PlanRow> rows;
  int joints = 0;
  with_model_file_config(a.model, [&](auto cfg, const char* preset) {
    rows = run_model<decltype(cfg)>(a, set, preset, &joints);
  });
  std::string csv = plan_csv_header(joints) + "\n";
  for (const PlanRow& r : rows) csv += format_plan_rows(r);
  if (a.out.empty()) {
    std::fputs(csv.c_str(), stdout);
  } else {
    write_file(a.out, std::vector<unsigned char>(csv.begin(), csv.end()));
  }
  if (a.quiet) return;
  FILE* term = a.out.empty() ? stderr : stdout;  // the summary goes to stdout only when the rows went to a file
  if (!a.out.empty()) std::fprintf(term, "wrote %s: %zu plans, %zu rows\n", a.out.c_str(), rows.size(), rows.size() * (rows.empty() ? 0 : rows.front().q.size()));
  std::map<std::string, int> statuses;
  double ess = 0;
  for (const PlanRow& r : rows) {
    ++statuses[r.predict_status == "kOk" ? r.plan_status : "prediction " + r.predict_status];
    ess += r.ess;
  }
  std::fprintf(term, "plans:");
  for (const auto& [name, n] : statuses) std::fprintf(term, " %s %d", name.c_str(), n);
  std::fprintf(term, "; mean ESS %.2f\n", rows.empty() ? 0.0 : ess / static_cast<double>(rows.size()));
}

}  // namespace

void register_plan_command(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* c = app.add_subcommand(
      "plan", "One plan per demo (observed up to a ratio, from the rest posture) with the controller's recognizer, predictor and planner");
  c->add_option("model", a->model, "Model file with planning sections (loaded as the controller loads it)")->required();
  c->add_option("demos", a->demos, "Demonstrations CSV (demo,label,t,hx,hy,hz,...)")->required();
  c->add_option("--ratio", a->ratio, "Observation ratio in (0, 1] before the plan")->capture_default_str();
  c->add_option("--seed", a->seed, "The planner's random seed (PlanRequest::seed), 0 .. 2^64-1")
      ->check(CLI::Validator(
          [](std::string& v) {
            static const std::string max = "18446744073709551615";
            const bool digits = !v.empty() && v.find_first_not_of("0123456789") == std::string::npos;
            const std::string d = digits ? v.substr(std::min(v.find_first_not_of('0'), v.size() - 1)) : v;
            const bool fits = digits && (d.size() < max.size() || (d.size() == max.size() && d <= max));
            return fits ? std::string() : "must be an integer in 0 .. " + max + ", got '" + v + "'";
          },
          "UINT64"))
      ->capture_default_str();
  c->add_option("--reward-weight", a->reward_weight,
                 "Weight of the reward in the sample scores (PlanRequest::reward_weight); negative: the model's "
                 "trained weight (the controller's), 1: the paper's")
      ->capture_default_str();
  c->add_option("-o,--output", a->out, "CSV to write (default: standard output)");
  c->add_flag("-q,--quiet", a->quiet, "No summary");
  c->callback([a] { run(*a); });
}

}  // namespace mf::apps
