// `motionflow eval`: the paper's experiments (docs/evaluation.md).
//  - RMS of the predicted robot trajectory per method (iaal, iaal_paper, mip) and observation ratio,
//  - recognition of the test demos per ratio,
//  - ablations (each departure from the paper alone),
//  - the obstacle experiment, the intention-switch experiment, plots (gnuplot).
// Desktop code: allocates, throws with clear messages.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace mf::apps {

struct EvalOptions {
  std::string train, test, out;
  std::string model;       ///< load this model instead of training (must be sbc/double)
  int clusters = 4;
  std::string arm = "baxter";
  std::uint64_t seed = 1;
  std::vector<double> ratios = {0.2, 0.4, 0.6, 0.8, 1.0};
  int obstacle_runs = 40;
  double obstacle_radius = 0.05;  ///< data-frame units (m)
  double replan_period = 2.0;     ///< intention-switch experiment (s of trajectory time)
  bool plots = true;
  bool ablation = true;
  int mip_folds = 5;
  bool mip_tune = true;
  std::function<void(const std::string&)> log;
};

struct MethodRatio {
  std::string method;
  int protocol = 1;  ///< 1: told the duration, whole trajectory; 2: not told, the rest of the motion
  double ratio = 0;
  double mean = 0, stddev = 0, median = 0;
  int n = 0;
};

struct EvalSummary {
  std::vector<MethodRatio> rms;            ///< per protocol, method and ratio
  std::vector<double> accuracy;            ///< recognition accuracy per ratio (labels needed)
  double obstacle_min_distance_min = 0;    ///< over runs, m (centre distance)
  double obstacle_min_clearance_min = 0;   ///< over runs, m (distance - radius)
  int obstacle_avoided = 0, obstacle_runs = 0;
  int obstacle_held = 0;                   ///< runs where no sample cleared the sphere (kObstacleNotCleared: hold)
  double obstacle_rms_increase_mean = 0;
  std::vector<std::string> switch_lines;   ///< intention switch results, one line per case
  int switch_followed = 0, switch_total = 0;     ///< switches whose new intention became the most likely
  double switch_delay_median = 0, switch_delay_max = 0;  ///< s, over the followed switches
  double seconds = 0;
};

EvalSummary run_eval(const EvalOptions& opt);

}  // namespace mf::apps
