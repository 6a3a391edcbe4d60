// The parts of `motionflow eval` (eval.hpp), one concept a file, and what they share:
//   eval.cpp              run_eval: the order of the work, the model and MIP, the output check
//   scoring.cpp           every method on every test demo and ratio, both protocols (rms.csv, ...)
//   tables.cpp            the RMS, ablation and recognition tables of summary.txt
//   obstacle.cpp          the obstacle experiment (obstacle.csv, its plot)
//   intention_switch.cpp  the intention-switch experiment (intention_switch.csv, its plot)
//   hull.cpp              targets outside the training demonstrations' hull (hull.csv, its table)
//   plots.cpp             the flow-field and prediction files, the RMS and flow-field plots, gnuplot
// Internal to apps/eval. Desktop code: allocates, throws with clear messages.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "common/demos_csv.hpp"
#include "eval/eval.hpp"
#include "eval/iaal.hpp"
#include "mip/mip.hpp"

namespace mf::apps::eval_detail {

struct Stats {
  double mean = 0, stddev = 0, median = 0;
};
/// Mean, sample standard deviation and median (zeros for no values).
Stats stats(std::vector<double> v);

// The observed prefix of a demo for ratio r: samples with t - t0 <= r * duration (at least one),
// the same definition for every method (mip::observe_prefix).
struct Prefix {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> h;
};
Prefix prefix_of(const Demo& d, double r);

/// The sampling seed of one test demo at one ratio.
std::uint64_t seed_for(std::uint64_t base, std::size_t demo, double ratio);

/// A progress line through opt.log (if set).
void say(const EvalOptions& opt, const std::string& s);

// rms[{protocol, method}][ratio] -> per-demo values; protocol 1 or 2.
using RmsTable = std::map<std::pair<int, std::string>, std::map<double, std::vector<double>>>;

struct TestResults {
  RmsTable rms;
  std::map<std::pair<std::string, double>, int> correct_by;  // per variant (ablation table)
  std::vector<double> plan_ms;
  std::map<std::size_t, std::map<std::string, Eigen::MatrixXd>> kept;  // paths at the plot ratio
};

/// The methods of the main tables and of rms_vs_ratio.
inline const std::vector<std::string> kMainMethods = {"iaal", "iaal_paper", "iaal_demo_mean", "mip"};

// ---- scoring.cpp
/// rms.csv, recognition.csv and ablation.csv over every test demo and ratio.
TestResults evaluate_test_demos(const EvalOptions& opt, const DemoSet& train, const DemoSet& test, Iaal& iaal,
                                const mip::Model& mipm);

// ---- tables.cpp
/// The RMS tables, recognition accuracy and planning time; sum.rms and sum.accuracy.
void print_tables(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, int NT, TestResults& res,
                  EvalSummary& sum);

// ---- obstacle.cpp
/// obstacle.csv and its table line; sum.obstacle_*.
void run_obstacle_experiment(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, Iaal& iaal,
                             EvalSummary& sum);
void plot_obstacle(const EvalOptions& opt);

// ---- intention_switch.cpp
/// intention_switch.csv and its table lines; sum.switch_*; returns the number of cases.
int run_intention_switch(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, Iaal& iaal,
                         EvalSummary& sum);
void plot_intention_switch(const EvalOptions& opt, const Model<Iaal::Cfg>& model, int switch_cases);

// ---- hull.cpp
/// Distance from x to the convex hull of pts (0 inside; infinity for no points).
double hull_distance(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& x);
/// hull.csv (each test demo's partner end point: distance outside the hull of the training end
/// points, to the nearest one) and the table of the default's and MIP's RMS against it.
void run_hull_experiment(std::ostringstream& table, const EvalOptions& opt, const DemoSet& train, const DemoSet& test,
                         TestResults& res);

// ---- plots.cpp
/// Each cluster's GP mean direction and variance on a grid over the training hand positions (flow_field.csv).
void write_flow_field(const EvalOptions& opt, const DemoSet& train, const Model<Iaal::Cfg>& model);
/// The kept predictions (plot ratio) of one test demo per label, with its true and human paths (predictions.csv).
void write_predictions(const EvalOptions& opt, const DemoSet& test, const Model<Iaal::Cfg>& model, int NT,
                       const std::map<std::size_t, std::map<std::string, Eigen::MatrixXd>>& kept);
/// Every plot (a warning and none without gnuplot).
void write_plots(const EvalOptions& opt, const Model<Iaal::Cfg>& model, RmsTable& rms, int switch_cases);
/// Runs gnuplot on a script (NAME.gp writes NAME.png); a warning through opt.log if it fails.
void run_gnuplot(const std::string& script_path, const EvalOptions& opt);

}  // namespace mf::apps::eval_detail
