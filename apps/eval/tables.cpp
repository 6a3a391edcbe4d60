// The tables of summary.txt: RMS per protocol, method and ratio, the ablations, recognition
// accuracy and planning time.
#include <cstdio>
#include <sstream>

#include "eval/eval_internal.hpp"

namespace mf::apps::eval_detail {

namespace {

// Mean +- std per ratio of every listed method that has results in this protocol.
void print_rms_table(std::ostringstream& table, RmsTable& rms, const std::vector<double>& ratios, int protocol,
                     const std::vector<std::string>& methods, const std::string& title) {
  char line[512];
  table << title << "\n";
  std::snprintf(line, sizeof line, "%-22s", "method");
  table << line;
  for (double r : ratios) {
    std::snprintf(line, sizeof line, "   r=%.1f          ", r);
    table << line;
  }
  table << "\n";
  for (const auto& m : methods) {
    const auto it = rms.find({protocol, m});
    if (it == rms.end()) continue;
    std::snprintf(line, sizeof line, "%-22s", m.c_str());
    table << line;
    for (double r : ratios) {
      const Stats s = stats(it->second[r]);
      std::snprintf(line, sizeof line, "  %.4f +- %.4f ", s.mean, s.stddev);
      table << line;
    }
    table << "\n";
  }
}

void print_rms_tables(std::ostringstream& table, const EvalOptions& opt, RmsTable& rms) {
  const std::vector<double>& ratios = opt.ratios;
  print_rms_table(table, rms, ratios, 1, kMainMethods,
                  "Protocol 1 (told the duration, the whole partner trajectory): RMS error (data units, mean +- std over "
                  "test demos)");
  table << "\n";
  print_rms_table(table, rms, ratios, 2, kMainMethods,
                  "Protocol 2 (not told the duration, the rest of the partner's motion from the newest sample, as the "
                  "controller): RMS error");
  if (!opt.ablation) return;
  table << "\n";
  print_rms_table(table, rms, ratios, 1,
                  {"iaal", "ours+no_conditioning", "iaal_demo_mean", "ours+no_rest_gate", "ours+full_window", "ours+paper_weights",
                   "ours+paper_prior", "ours+paper_tau", "iaal_paper"},
                  "Ablation (protocol 1): the default (iaal) with one of its choices undone at a time");
  table << "\n";
  print_rms_table(table, rms, ratios, 2, {"iaal", "ours+no_conditioning", "iaal_demo_mean", "hold_start", "mip"},
                  "Ablation (protocol 2): without conditioning on the observed human, the previous default, the partner held "
                  "at its start");
  table << "\n";
  print_rms_table(table, rms, ratios, 1, {"iaal", "iaal_prior_mean", "label_mean_oracle", "hold_start", "mip"},
                  "Where the error comes from (protocol 1): the default, its prior mean before sampling, the mean robot path "
                  "of the test demo's own label (an always-right recogniser), the partner held at its start, MIP");
}

// Recognition accuracy per variant (with --ablation) and of the default (into sum.accuracy).
void print_accuracy(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, TestResults& res,
                    EvalSummary& sum) {
  if (!test.has_labels) return;
  char line[512];
  const double n = static_cast<double>(test.demos.size());
  if (opt.ablation) {
    table << "\nRecognition accuracy per variant (most likely cluster's label = the demo's label):\n";
    for (const std::string m : {"iaal", "ours+no_rest_gate", "ours+full_window", "iaal_paper"}) {
      std::snprintf(line, sizeof line, "%-22s", m.c_str());
      table << line;
      for (double r : opt.ratios) {
        std::snprintf(line, sizeof line, "  r=%.1f: %.3f", r, static_cast<double>(res.correct_by[{m, r}]) / n);
        table << line;
      }
      table << "\n";
    }
  }
  table << "\nRecognition accuracy of the most likely cluster's label (iaal):";
  for (double r : opt.ratios) {
    const double acc = static_cast<double>(res.correct_by[{"iaal", r}]) / n;
    sum.accuracy.push_back(acc);
    std::snprintf(line, sizeof line, "  r=%.1f: %.3f", r, acc);
    table << line;
  }
  table << "\n";
}

}  // namespace

// The RMS tables, recognition accuracy and planning time; sum.rms and sum.accuracy.
void print_tables(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, int NT, TestResults& res,
                  EvalSummary& sum) {
  print_rms_tables(table, opt, res.rms);
  print_accuracy(table, opt, test, res, sum);
  const Stats pst = stats(res.plan_ms);
  char line[512];
  std::snprintf(line, sizeof line, "Planning time per prediction: median %.1f ms, mean %.1f ms (S = %d, T = %d)\n", pst.median,
                pst.mean, SbcDouble::kSamples, NT);
  table << line;
  for (const auto& [key, by_ratio] : res.rms)
    for (double r : opt.ratios) {
      const auto it = by_ratio.find(r);
      if (it == by_ratio.end()) continue;
      const Stats s = stats(it->second);
      sum.rms.push_back(MethodRatio{key.second, key.first, r, s.mean, s.stddev, s.median, static_cast<int>(it->second.size())});
    }
}

}  // namespace mf::apps::eval_detail
