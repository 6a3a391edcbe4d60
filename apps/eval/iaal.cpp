#include "eval/iaal.hpp"

#include <chrono>
#include <cstring>
#include <stdexcept>

#include "common/error.hpp"
#include "motionflow/model_format.hpp"

namespace mf::apps {

Iaal::Iaal(const std::vector<unsigned char>& bytes)
    : storage_(bytes.size() / 8 + 1),
      model_(std::make_unique<Model<Cfg>>()),
      rec_(std::make_unique<Recognizer<Cfg>>()),
      planner_(std::make_unique<Planner<Cfg>>()),
      plan_(std::make_unique<Plan<Cfg>>()),
      predictor_(std::make_unique<Predictor<Cfg>>()),
      prediction_(std::make_unique<Prediction<Cfg>>()) {
  std::memcpy(storage_.data(), bytes.data(), bytes.size());
  LoadDiagnostics d;
  const Status s = load_model<Cfg>(storage_.data(), bytes.size(), model_.get(), &d);
  if (s != Status::kOk)
    throw Error(std::string("model does not load as an sbc/double model: ") + status_name(s) + ": " +
                             status_message(s));
  if (rec_->bind(*model_) != Status::kOk) throw Error("recognizer does not bind");

  if (planner_->bind(*model_) != Status::kOk || predictor_->bind(*model_) != Status::kOk)
    throw Error("model has no planning sections");
  scale_ = model_->param(format::kDataToRobotScale);
  for (int i = 0; i < 9; ++i) R_(i / 3, i % 3) = model_->param(format::kDataToRobotR + i);
  for (int i = 0; i < 3; ++i) t_(i) = model_->param(format::kDataToRobotT + i);
}

IaalPrediction Iaal::predict(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& h,
                             const Eigen::Vector3d& robot_start, const IaalVariant& v, std::uint64_t seed,
                             double duration, const Obstacle* obstacle) {
  IaalPrediction out;
  reset(v);
  Recognizer<Cfg>& rec = *rec_;
  for (std::size_t i = 0; i < t.size(); ++i) rec.push_vec(t[i], h[i]);
  const int K = model_->num_clusters;
  out.cluster = rec.most_likely();
  out.confidence = rec.confidence();
  out.descriptor = Eigen::Map<const Eigen::VectorXd>(rec.descriptor(), K);
  double w[Cfg::kDemos];
  rec.demo_weights(w, v.paper_demo_weights ? 1.0 : model_->demo_weight_temp);
  PlanRequest<Cfg> rq;
  rq.descriptor = rec.descriptor();
  rq.demo_weights = w;
  rq.prior = v.prior;
  if (v.prior == PriorMean::kPredicted) {
    PredictRequest pq;
    pq.duration_s = duration > 0 ? duration : 0.0;
    pq.span = duration > 0 ? PredictSpan::kWhole : PredictSpan::kRemaining;
    if (v.no_conditioning) pq.ridge = 1e12;
    pq.has_partner_start = true;  // every method is given the robot's start position
    const Eigen::Vector3d rs = to_robot(robot_start);
    for (int c = 0; c < 3; ++c) pq.partner_start[c] = rs[c];
    const Status ps = predictor_->predict(rec, pq, prediction_.get());
    if (ps != Status::kOk) throw Error(std::string("prediction failed: ") + status_message(ps));
    rq.prior_path = prediction_->path;
    rq.prior_velocity_end = prediction_->velocity_end;
    out.start_s = prediction_->start_s;
    out.span_s = prediction_->span_s;
  } else if (duration > 0) {
    out.start_s = 0;
    out.span_s = duration;
  } else {  // the node's former rule: the whole demonstrated motion from now, over the mean duration
    out.start_s = t.back() - t.front();
    out.span_s = model_->param(format::kMeanDuration);
  }
  rq.temperature = v.temperature;
  rq.tau = 1.0;
  rq.seed = seed;
  // The robot's start pose: IK of its start position from the rest posture.
  const auto& ch = planner_->chain();
  FramePose<double> fr[Cfg::kFrames];
  auto q = ch.rest_posture();
  ch.ik(to_robot(robot_start), ch.hand_frame(), q, 4 * model_->ik_iterations, model_->ik_damping, 0.0, fr);
  if (v.prior == PriorMean::kPredicted && duration <= 0) {
    // Protocol 2: the arm is where the prediction puts the partner now (as it is on the
    // controller when it has followed its plans), not back at the start.
    const Eigen::Vector3d now(prediction_->path[0][0], prediction_->path[0][1], prediction_->path[0][2]);
    ch.ik(now, ch.hand_frame(), q, 4 * model_->ik_iterations, model_->ik_damping, 0.0, fr);
  }
  for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = q[j];
  if (obstacle) {
    rq.num_obstacles = 1;
    const Eigen::Vector3d c = to_robot(obstacle->center);
    for (int k = 0; k < 3; ++k) rq.obstacles[0].center[k] = c[k];
    rq.obstacles[0].radius = obstacle->radius * scale_;
  }
  const auto t0 = std::chrono::steady_clock::now();
  out.status = planner_->plan(rq, plan_.get());
  out.plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const int NT = Cfg::kSteps;
  out.path.resize(NT, 3);
  for (int a = 0; a < 4; ++a) out.points[static_cast<std::size_t>(a)].resize(NT, 3);
  double dmin = 1e300;
  for (int k = 0; k < NT; ++k) {
    out.path.row(k) = to_data(Eigen::Vector3d(plan_->ee[k][0], plan_->ee[k][1], plan_->ee[k][2])).transpose();
    for (int a = 0; a < 4; ++a) {
      const Eigen::Vector3d p = to_data(Eigen::Vector3d(plan_->points[a][k][0], plan_->points[a][k][1], plan_->points[a][k][2]));
      out.points[static_cast<std::size_t>(a)].row(k) = p.transpose();
      if (obstacle) dmin = std::min(dmin, (p - obstacle->center).norm());
    }
  }
  out.min_distance = obstacle ? dmin : 0.0;
  out.ess = plan_->ess;
  out.entropy = plan_->entropy;
  out.tau = plan_->tau;
  out.rounds = plan_->rounds;
  out.chosen_sample = plan_->chosen_sample;
  return out;
}

void Iaal::reset(const IaalVariant& v) {
  RecognizerOptions ro;
  if (v.full_window) ro.window = Cfg::kWindow;
  if (v.no_rest_gate) ro.rest_gate = RestGate::kOff;
  if (v.no_switch_rule) ro.switch_window = 0;
  if (ro.switch_window >= (ro.window > 0 ? ro.window : model_->window)) ro.switch_window = 0;
  rec_->bind(*model_, ro);  // binds and resets; cannot fail for a loaded model and valid options
}

Eigen::MatrixXd robot_target(const Demo& d, int n, double from) {
  Eigen::MatrixXd out(n, 3);
  const double t0 = d.t.front(), dur = d.duration();
  std::size_t j = 0;
  for (int k = 0; k < n; ++k) {
    const double tk = t0 + from + (dur - from) * k / (n - 1.0);
    while (j + 1 < d.t.size() && d.t[j + 1] < tk) ++j;
    if (j + 1 >= d.t.size()) {
      out.row(k) = d.r.back().transpose();
      continue;
    }
    const double f = std::min(1.0, std::max(0.0, (tk - d.t[j]) / (d.t[j + 1] - d.t[j])));
    out.row(k) = ((1 - f) * d.r[j] + f * d.r[j + 1]).transpose();
  }
  return out;
}

double path_rms(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return std::sqrt((a - b).rowwise().squaredNorm().mean());
}

}  // namespace mf::apps
