// Aggregate figures of a demonstrations CSV (`motionflow describe`), with the definitions of
// /work/shared/notes/recorded-motion.md made exact (docs/synth.md, "motionflow describe"):
//  - per demo: duration t_last - t_first (s), samples n, rate (n - 1) / duration (Hz);
//  - sample-to-sample hand speed v_k = |h_{k+1} - h_k| / (t_{k+1} - t_k); its p99 within the demo;
//    a jump is some v_k > 3 m/s;
//  - hand noise: for k = 2 .. n-3 the residual h_k - mean(h_{k-2} .. h_{k+2}) (a 3-vector), its
//    RMS length sqrt(mean |r_k|^2) in mm (demos of fewer than 5 samples have none);
//  - at rest at the start (end): the median of the v_k whose interval lies within the first (last)
//    0.3 s (at least one interval) is below 0.1 m/s;
//  - partner path extent: the largest distance of a partner sample from the partner's first
//    sample (m); end-to-start / extent: |r_last - r_first| / extent (0 when the extent is 0);
//  - coupling: within a label with 3 or more demos, per axis, |Pearson correlation| over its demos
//    of the human's and the partner's farthest-from-start samples (the first sample farthest from
//    the agent's own first sample); an axis without variance gives no value.
// Percentiles p10/p50/p90 interpolate linearly between order statistics (position p (n - 1)).
#pragma once

#include <string>
#include <vector>

#include "common/demos_csv.hpp"

namespace mf::apps {

/// The figures of one demo. Fields that need the partner are 0 without one.
struct DemoFigures {
  double duration = 0, samples = 0, rate = 0;
  double speed_p99 = 0;   ///< m/s
  bool jump = false;      ///< some sample-to-sample speed > 3 m/s
  double noise_mm = -1;   ///< RMS residual to the centred 5-sample mean; -1: fewer than 5 samples
  bool start_rest = false, end_rest = false;
  double extent = 0;      ///< partner: max distance from its first sample (m)
  double end_ratio = 0;   ///< partner: |last - first| / extent
  Eigen::Vector3d human_far = Eigen::Vector3d::Zero(), partner_far = Eigen::Vector3d::Zero();
};

struct Spread {
  double p10 = 0, p50 = 0, p90 = 0;
  std::size_t n = 0;  ///< how many values (0: none, the figure is "n/a")
};

struct Description {
  std::size_t demos = 0, labels = 0;
  bool has_labels = false, has_robot = false;
  Spread duration, samples, rate, speed_p99, noise_mm, extent, end_ratio, coupling;
  double jump_fraction = 0, start_rest_fraction = 0, end_rest_fraction = 0;
};

constexpr double kJumpSpeed = 3.0;     ///< m/s
constexpr double kRestSpeed = 0.1;     ///< m/s, median speed below this over the window is "at rest"
constexpr double kRestWindow = 0.3;    ///< s

/// Linear-interpolation percentile (p in [0, 1]) of values (copied and sorted); 0 for none.
double percentile(std::vector<double> values, double p);
Spread spread(const std::vector<double>& values);
/// |Pearson correlation| of x and y; negative (no value) for fewer than 3 points or no variance.
double abs_correlation(const std::vector<double>& x, const std::vector<double>& y);

DemoFigures describe_demo(const Demo& d);
Description describe(const DemoSet& set);
/// The coupling values (one per label with >= 3 demos and axis with variance), label by label in
/// order of first appearance, x y z.
std::vector<double> coupling_values(const std::vector<Demo>& demos);

/// Plain text in the layout of recorded-motion.md (title line "## <title>").
std::string format_description(const Description& d, const std::string& title);
/// key,value lines (header "figure,value"); fractions as fractions, not percent.
std::string format_description_csv(const Description& d);

}  // namespace mf::apps
