// IAAL (the paper's "intention aware apprenticeship learning"): recognition + final pose + GRP
// planning through the same core code the controller runs (mf::Recognizer, mf::Planner on a
// model file loaded by mf::load_model), wrapped for evaluation in the data's own frame.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"

namespace mf::apps {

/// The choices where the project departs from the paper; `paper()` is the paper's method.
struct IaalVariant {
  std::string name = "iaal";
  PriorMean prior = PriorMean::kPredicted;    ///< paper: kPaper (three anchors); kDemo: the previous default
  bool paper_demo_weights = false;            ///< paper: final-pose weights exp(-d^2) (temperature 1)
  Temperature temperature = Temperature::kEss;  ///< paper: kFixed, tau = 1 (raw exp(R))
  bool full_window = false;                   ///< paper: the whole observation (window = kWindow), not the trained window
  bool no_rest_gate = false;                  ///< paper: every sample enters the window, also at rest
  bool no_switch_rule = false;                ///< no change-of-intention rule (the window alone forgets)
  bool no_conditioning = false;               ///< kPredicted without conditioning: the clusters' mean paths (ablation)
  static IaalVariant ours() { return {}; }
  static IaalVariant paper() { return {"iaal_paper", PriorMean::kPaper, true, Temperature::kFixed, true, true}; }
  /// The previous default: the final-pose weights' mean of the demonstrated robot paths.
  static IaalVariant demo_mean() {
    IaalVariant v;
    v.name = "iaal_demo_mean";
    v.prior = PriorMean::kDemo;
    return v;
  }
};

struct Obstacle {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< data frame
  double radius = 0;                                 ///< data-frame units
};

struct IaalPrediction {
  Eigen::MatrixXd path;            ///< T x 3 end-effector path, data frame, at start_s + k span_s / (T - 1)
  double start_s = 0, span_s = 0;  ///< times of the path after the observation's first sample (s)
  std::array<Eigen::MatrixXd, 4> points;  ///< hand, wrist, elbow, shoulder paths (data frame)
  int cluster = -1;
  double confidence = 0;
  Eigen::VectorXd descriptor;
  Status status = Status::kOk;
  double ess = 0, entropy = 0, tau = 0;
  double min_distance = 0;         ///< min over the four points of the distance to the obstacle centre (data frame)
  int rounds = 0;
  int chosen_sample = -1;          ///< Plan::chosen_sample (>= 0: the weighted plan touched the obstacle)
  double plan_ms = 0;
};

class Iaal {
 public:
  using Cfg = SbcDouble;
  /// bytes: a model file for the sbc preset, double (validated with the core's loader).
  explicit Iaal(const std::vector<unsigned char>& bytes);
  const Model<Cfg>& model() const { return *model_; }
  int steps() const { return Cfg::kSteps; }

  /// Observes the given human samples (a prefix of a demo), then plans from the robot's start
  /// position (data frame) with the variant's choices. duration > 0 (protocol 1): the whole
  /// motion lasts this long from t[0] and the plan spans it; duration <= 0 (protocol 2, the
  /// controller's): the plan spans the rest of the motion from the newest sample, as long as
  /// the node's rule makes it (predicted by mf::Predictor; the mean demo duration for the
  /// kDemo and kPaper priors, as the node did before).
  IaalPrediction predict(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& h,
                         const Eigen::Vector3d& robot_start, const IaalVariant& v, std::uint64_t seed,
                         double duration, const Obstacle* obstacle = nullptr);
  /// Streaming use (intention switch): reset (with the variant's recognizer options), then push
  /// samples one at a time.
  void reset(const IaalVariant& v = IaalVariant::ours());
  Status push(double t, const Eigen::Vector3d& h) { return rec_->push_vec(t, h); }
  const Recognizer<Cfg>& recognizer() const { return *rec_; }
  /// The planner's full output of the last predict() (prior mean path, target, weights' ESS, ...).
  const Plan<Cfg>& last_plan() const { return *plan_; }
  /// The partner prediction of the last predict() with the kPredicted prior.
  const Prediction<Cfg>& last_prediction() const { return *prediction_; }

  Eigen::Vector3d to_robot(const Eigen::Vector3d& p) const { return scale_ * (R_ * p) + t_; }
  Eigen::Vector3d to_data(const Eigen::Vector3d& p) const { return R_.transpose() * (p - t_) / scale_; }

 private:
  std::vector<std::uint64_t> storage_;
  std::unique_ptr<Model<Cfg>> model_;
  std::unique_ptr<Recognizer<Cfg>> rec_;
  std::unique_ptr<Planner<Cfg>> planner_;
  std::unique_ptr<Plan<Cfg>> plan_;
  std::unique_ptr<Predictor<Cfg>> predictor_;
  std::unique_ptr<Prediction<Cfg>> prediction_;
  double scale_ = 1;
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_ = Eigen::Vector3d::Zero();
};

/// A demo's robot trajectory at n times evenly spaced over [from, duration] (seconds after its
/// first sample; from = 0: the n phases k / (n - 1) of its duration), linear in time.
Eigen::MatrixXd robot_target(const Demo& d, int n, double from = 0.0);
double path_rms(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

}  // namespace mf::apps
