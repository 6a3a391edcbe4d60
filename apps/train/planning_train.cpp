#include "train/planning_train.hpp"
#include "common/text.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "motionflow/kinematics.hpp"
#include "motionflow/model.hpp"
#include "motionflow/recognizer.hpp"
#include "train/prediction_train.hpp"
#include "train/trainer.hpp"

namespace mf::apps {

namespace {

constexpr int kDeskJ = 32, kDeskF = 64;
using DeskChain = mf::Chain<double, kDeskJ, kDeskF>;

void pack_chain(const RobotDescription& r, std::vector<std::uint32_t>& types, std::vector<double>& data) {
  types.clear();
  data.clear();
  for (const ChainFrame& f : r.chain) {
    types.push_back(static_cast<std::uint32_t>(f.type));
    double v[format::kChainStride];
    pack_chain_frame(f, v);
    data.insert(data.end(), v, v + format::kChainStride);
  }
}

}  // namespace

int RobotDescription::joints() const {
  int n = 0;
  for (const auto& f : chain)
    if (f.type != format::FrameType::kFixed) ++n;
  return n;
}

RobotDescription cartesian_robot(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) {
  RobotDescription r;
  r.name = "cartesian";
  r.kind = format::ArmKind::kCartesian;
  const char* names[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c) {
    ChainFrame f;
    f.name = names[c];
    f.joint_name = names[c];
    f.type = format::FrameType::kPrismatic;
    f.axis = Eigen::Vector3d::Unit(c);
    f.lower = lower(c);
    f.upper = upper(c);
    f.rest = 0.5 * (lower(c) + upper(c));
    r.chain.push_back(f);
  }
  r.points = {{2, 2, 2, 2}};
  return r;
}

DesktopArm::DesktopArm(const RobotDescription& r) {
  if (r.chain.empty()) throw ModelError("robot description has no frames");
  if (static_cast<int>(r.chain.size()) > kDeskF || r.joints() > kDeskJ)
    throw ModelError("robot description is larger than the desktop limit of 64 frames / 32 joints");
  pack_chain(r, types_, data_);
  nf_ = static_cast<int>(r.chain.size());
  nj_ = r.joints();
  points_ = r.points;
}

namespace {
struct BoundChain {
  DeskChain chain;
  std::vector<mf::FramePose<double>> frames = std::vector<mf::FramePose<double>>(kDeskF);
};
std::unique_ptr<BoundChain> bind_chain(const std::vector<std::uint32_t>& types, const std::vector<double>& data, int nf,
                                       const std::array<int, 4>& points) {
  auto b = std::make_unique<BoundChain>();
  if (b->chain.bind(types.data(), data.data(), nf, points.data()) != Status::kOk)
    throw ModelError("robot chain does not fit the desktop chain limits");
  return b;
}
DeskChain::JointVec to_joint(const Eigen::VectorXd& q) {
  DeskChain::JointVec v = DeskChain::JointVec::Zero();
  for (Eigen::Index j = 0; j < q.size() && j < kDeskJ; ++j) v[j] = q[j];
  return v;
}
}  // namespace

Eigen::VectorXd DesktopArm::rest() const {
  auto b = bind_chain(types_, data_, nf_, points_);
  return b->chain.rest_posture().head(nj_);
}
Eigen::VectorXd DesktopArm::lower() const {
  auto b = bind_chain(types_, data_, nf_, points_);
  Eigen::VectorXd v(nj_);
  for (int j = 0; j < nj_; ++j) v[j] = b->chain.lower(j);
  return v;
}
Eigen::VectorXd DesktopArm::upper() const {
  auto b = bind_chain(types_, data_, nf_, points_);
  Eigen::VectorXd v(nj_);
  for (int j = 0; j < nj_; ++j) v[j] = b->chain.upper(j);
  return v;
}
Eigen::Vector3d DesktopArm::point(const Eigen::VectorXd& q, int a) const {
  auto b = bind_chain(types_, data_, nf_, points_);
  b->chain.forward(to_joint(q), b->frames.data());
  return b->frames[static_cast<std::size_t>(points_[static_cast<std::size_t>(a)])].p;
}
// The core's Chain::ik (kinematics.hpp: the same steps, in the same order) with each step's
// system of the arm's own size, nj x nj: the core's chain at the 32-joint desktop capacity would
// solve 32 x 32 systems whose padding rows are decoupled and solve to zeros. Forward kinematics
// and the Jacobian are the core's (their cost does not depend on the capacity). Equal to the
// core's ik within rounding (tests/planning/test_kinematics.cpp compares them).
double DesktopArm::ik(const Eigen::Vector3d& x, Eigen::VectorXd& q, int iterations, double damping) const {
  auto b = bind_chain(types_, data_, nf_, points_);
  const DeskChain& c = b->chain;
  const int n = nj_, e = points_[0];
  DeskChain::JointVec qq = to_joint(q);
  c.clamp_to_limits(qq);
  DeskChain::JointVec best = qq;
  double best_err = -1;
  const double step_max = 0.2 * c.reach_scale();
  const DeskChain::JointVec rest = c.rest_posture();
  const double fade = 0.75 * static_cast<double>(iterations > 0 ? iterations : 1);
  DeskChain::Jacobian Jm;
  Eigen::MatrixXd H(n, n);
  Eigen::VectorXd g(n);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(n);
  for (int it = 0; it <= iterations; ++it) {
    c.forward(qq, b->frames.data());
    const Eigen::Vector3d err = x - b->frames[static_cast<std::size_t>(e)].p;
    const double en = err.norm();
    if (best_err < 0 || en < best_err) {
      best_err = en;
      best = qq;
    }
    if (it == iterations) break;
    Eigen::Vector3d step = err;
    if (en > step_max) step *= step_max / en;
    c.position_jacobian(b->frames.data(), e, Jm);
    double w = 1.0 - static_cast<double>(it) / fade;
    w = w > 0 ? w * damping : 0.0;
    const auto Jn = Jm.leftCols(n);
    H.noalias() = Jn.transpose() * Jn;
    H.diagonal().array() += damping * damping + w * w;
    g.noalias() = Jn.transpose() * step;
    g += (w * w) * (rest.head(n) - qq.head(n));
    qq.head(n) += ldlt.compute(H).solve(g);
    c.clamp_to_limits(qq);
  }
  q = best.head(n);
  return best_err;
}
double DesktopArm::reach() const {
  // Sum of the frame offsets from the shoulder point's frame to the hand.
  double s = 0;
  for (int f = points_[3] + 1; f <= points_[0] && f < nf_; ++f) {
    const double* c = data_.data() + f * format::kChainStride;
    s += std::sqrt(c[format::kChainP] * c[format::kChainP] + c[format::kChainP + 1] * c[format::kChainP + 1] +
                   c[format::kChainP + 2] * c[format::kChainP + 2]);
  }
  return s;
}

namespace {

// Descriptors phi(xi_H_{i,1:t}) of every training demo at every grid step, through the core
// Recognizer of the chosen preset (double scalar), exactly as the controller computes them.
template <class Cfg>
std::vector<Eigen::MatrixXd> descriptors_for(const TrainedModel& trained, const std::vector<PreparedDemo>& demos) {
  TrainedModel rec = trained;
  rec.has_planning = false;
  const auto caps = Capacities::of<Cfg>("train");
  rec.demo_robot_path.assign(rec.demos.size(), Eigen::MatrixXd::Zero(Cfg::kSteps, 3));
  rec.demo_final_pos.assign(rec.demos.size(), Eigen::Vector3d::Zero());
  rec.demo_final_vel.assign(rec.demos.size(), Eigen::Vector3d::Zero());
  const std::vector<unsigned char> bytes = serialize_model(rec, caps, 8);
  std::vector<std::uint64_t> aligned(bytes.size() / 8 + 1);
  std::memcpy(aligned.data(), bytes.data(), bytes.size());
  auto model = std::make_unique<Model<Cfg>>();
  if (load_model<Cfg>(aligned.data(), bytes.size(), model.get()) != Status::kOk)
    throw ModelError("internal: the recognition model does not load");
  auto r = std::make_unique<Recognizer<Cfg>>();
  r->bind(*model, RecognizerOptions{false});
  std::vector<Eigen::MatrixXd> out;
  for (const auto& d : demos) {
    r->reset();
    Eigen::MatrixXd phi(d.hx.rows(), model->num_clusters);
    // Grid samples are pushed at their grid times: the resampler passes them through.
    for (Eigen::Index t = 0; t < d.hx.rows(); ++t) {
      const double x[3] = {d.hx(t, 0), d.hx(t, 1), d.hx(t, 2)};
      r->push(d.t0 + static_cast<double>(t) / trained.rate, x);
      for (int k = 0; k < model->num_clusters; ++k) phi(t, k) = r->descriptor()[k];
    }
    out.push_back(phi);
  }
  return out;
}

double mean_std(const Eigen::MatrixXd& X) {
  if (X.rows() < 2) return 0;
  const Eigen::RowVectorXd mu = X.colwise().mean();
  const double var = (X.rowwise() - mu).array().square().sum() / static_cast<double>((X.rows() - 1) * X.cols());
  return std::sqrt(var);
}

double se(double a, double b, double l) { return std::exp(-(a - b) * (a - b) / (2 * l * l)); }

}  // namespace

Eigen::MatrixXd dmrl_kernel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, int k, double len_phi, double len_x) {
  Eigen::MatrixXd Kab(A.rows(), B.rows());
  const double ip = 1.0 / (2 * len_phi * len_phi), ix = 1.0 / (2 * len_x * len_x);
  for (Eigen::Index a = 0; a < A.rows(); ++a)
    for (Eigen::Index b = 0; b < B.rows(); ++b) {
      const double dp = (A.row(a).head(k) - B.row(b).head(k)).squaredNorm();
      const double dx = (A.row(a).tail(3) - B.row(b).tail(3)).squaredNorm();
      Kab(a, b) = std::exp(-dp * ip - dx * ix);
    }
  return Kab;
}

Eigen::VectorXd dmrl_fit(const Eigen::MatrixXd& U, const Eigen::MatrixXd& D, int k, double len_phi, double len_x,
                         double lambda, double beta) {
  const Eigen::MatrixXd Kuu = dmrl_kernel(U, U, k, len_phi, len_x);
  const Eigen::VectorXd mu = dmrl_kernel(U, D, k, len_phi, len_x).rowwise().mean();
  Eigen::MatrixXd A = lambda * Kuu;
  A.diagonal().array() += beta;
  return A.ldlt().solve(Kuu * mu);
}

namespace {

// ---- train_planning's steps, in order (docs/training.md, docs/planning.md) ---------------------

// A progress line, also kept in the report's notes.
void note(TrainResult& res, const TrainOptions& opt, const std::string& s) {
  if (opt.log) opt.log(s);
  res.report.notes.push_back(s);
}

// Every robot grid position of every demo (data frame).
std::vector<Eigen::Vector3d> robot_points(const std::vector<PreparedDemo>& demos) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& d : demos)
    for (Eigen::Index t = 0; t < d.rx.rows(); ++t) pts.push_back(d.rx.row(t).transpose());
  return pts;
}

// The arm: the given one, or (no chain) a Cartesian robot whose x, y, z limits span the data
// plus a quarter of its extent. Throws when the preset cannot hold it.
RobotDescription choose_robot(TrainResult& res, const TrainOptions& opt, const Capacities& caps,
                              const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  RobotDescription robot = opt.robot;
  if (robot.chain.empty()) {
    const double margin = 0.25 * (hi - lo).maxCoeff() + 1e-6;
    robot = cartesian_robot(lo.array() - margin, hi.array() + margin);
    note(res, opt, "arm: cartesian, limits = robot data box + " + fmt("%.3g", margin) + " m");
  }
  if (robot.joints() > caps.joints())
    throw ModelError("preset '" + caps.name + "' holds " + std::to_string(caps.joints()) + " joints; robot '" + robot.name +
                     "' has " + std::to_string(robot.joints()));
  if (static_cast<int>(robot.chain.size()) > caps.frames())
    throw ModelError("preset '" + caps.name + "' holds " + std::to_string(caps.frames()) + " chain frames; robot '" +
                     robot.name + "' has " + std::to_string(robot.chain.size()));
  return robot;
}

// The data -> robot transform and the rest posture. Reachability of the data in the robot's own
// frame (every third point); else scale + translate it into the arm's workspace (a sphere in
// front of the shoulder), as the paper did for Manipulator-X. Rest posture: IK of the mean robot
// start, from the middle of the limits (clamped into the limits).
void place_robot(TrainResult& res, const TrainOptions& opt, RobotDescription& robot, const std::vector<Eigen::Vector3d>& pts,
                 int iters) {
  TrainedModel& m = res.model;
  const auto& demos = res.demos;
  m.data_to_robot_scale = 1.0;
  m.data_to_robot_R.setIdentity();
  m.data_to_robot_t.setZero();
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  for (const auto& d : demos) start += d.rx.row(0).transpose();
  start /= static_cast<int>(demos.size());
  for (auto& f : robot.chain)
    if (f.type != format::FrameType::kFixed) f.rest = 0.5 * (f.lower + f.upper);
  DesktopArm arm0(robot);
  const double damping0 = 0.05 * std::max(arm0.reach(), 0.1);
  if (robot.kind != format::ArmKind::kCartesian) {
    const double tol = 0.01 * std::max(arm0.reach(), 0.1);
    int unreachable = 0;
    for (std::size_t i = 0; i < pts.size(); i += 3) {
      Eigen::VectorXd q = arm0.rest();
      if (arm0.ik(pts[i], q, iters, damping0) > tol) ++unreachable;
    }
    if (unreachable > 0) {
      const Eigen::Vector3d shoulder = arm0.point(arm0.rest(), 3);
      const double R = arm0.reach();
      const Eigen::Vector3d center = shoulder + Eigen::Vector3d(0.55 * R, 0, 0);
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& p : pts) c += p;
      c /= static_cast<double>(pts.size());
      double rd = 0;
      for (const auto& p : pts) rd = std::max(rd, (p - c).norm());
      const double s = std::min(1.0, 0.35 * R / std::max(rd, 1e-9));
      m.data_to_robot_scale = s;
      m.data_to_robot_t = center - s * c;
      note(res, opt, "arm: " + std::to_string(unreachable) + " of " + std::to_string((pts.size() + 2) / 3) +
                         " sampled robot positions out of reach: data scaled by " + fmt("%.4g", s) + " and moved into the workspace");
    } else {
      note(res, opt, "arm: all sampled robot positions reachable in the data frame (identity transform)");
    }
  }
  start = m.data_to_robot_scale * (m.data_to_robot_R * start) + m.data_to_robot_t;
  Eigen::VectorXd q = arm0.rest();
  arm0.ik(start, q, 4 * iters, damping0);
  int j = 0;
  for (auto& f : robot.chain)
    if (f.type != format::FrameType::kFixed) f.rest = std::min(std::max(q[j++], f.lower), f.upper);
}

// Rows of X (data frame) in the robot frame.
Eigen::MatrixXd to_robot(const TrainedModel& m, const Eigen::MatrixXd& X) {
  Eigen::MatrixXd Y = (m.data_to_robot_scale * (X * m.data_to_robot_R.transpose())).rowwise() + m.data_to_robot_t.transpose();
  return Y;
}

// Robot paths at S normalised times, final positions and normalised-time final velocities.
void robot_paths(TrainedModel& m, const std::vector<PreparedDemo>& demos, int S) {
  m.demo_robot_path.clear();
  m.demo_final_pos.clear();
  m.demo_final_vel.clear();
  for (const auto& d : demos) {
    const Eigen::MatrixXd rx = to_robot(m, d.rx);
    const Eigen::MatrixXd path = normalised_path(rx, S);
    m.demo_robot_path.push_back(path);
    m.demo_final_pos.push_back(path.row(S - 1).transpose());
    const Eigen::Vector3d v = m.data_to_robot_scale * (m.data_to_robot_R * d.rv.row(d.rv.rows() - 1).transpose());
    m.demo_final_vel.push_back(v * d.duration);
  }
}

// GRP sampling gains from the data: the spread of the demonstrated robot paths (in joint space,
// by IK along each path) around their cluster's mean, per joint (at least 2 % of its half range).
// The model then holds the chain and its IK settings.
void grp_gains(TrainResult& res, const TrainOptions& opt, RobotDescription& robot, int S, int iters) {
  TrainedModel& m = res.model;
  const int n = static_cast<int>(res.demos.size());
  const int nk = static_cast<int>(m.clusters.size());
  DesktopArm arm(robot);
  const double damping = 0.05 * std::max(arm.reach(), 0.1);
  const int nj = arm.joints();
  std::vector<Eigen::MatrixXd> qpaths;
  for (int i = 0; i < n; ++i) {
    Eigen::MatrixXd qp(S, nj);
    Eigen::VectorXd q = arm.rest();
    for (int t = 0; t < S; ++t) {
      arm.ik(m.demo_robot_path[static_cast<std::size_t>(i)].row(t).transpose(), q, t == 0 ? iters : iters / 4, damping);
      qp.row(t) = q.transpose();
    }
    qpaths.push_back(qp);
  }
  Eigen::VectorXd spread = Eigen::VectorXd::Zero(nj);
  int groups = 0;
  for (int k = 0; k < nk; ++k) {
    std::vector<int> mem;
    for (int i = 0; i < n; ++i)
      if (res.assignment[static_cast<std::size_t>(i)] == k) mem.push_back(i);
    if (mem.size() < 2) continue;
    ++groups;
    for (int j = 0; j < nj; ++j) {
      Eigen::MatrixXd vals(static_cast<Eigen::Index>(mem.size()), S);
      for (std::size_t a = 0; a < mem.size(); ++a) vals.row(static_cast<Eigen::Index>(a)) = qpaths[static_cast<std::size_t>(mem[a])].col(j).transpose();
      spread(j) += mean_std(vals);
    }
  }
  if (groups) spread /= groups;
  {
    const Eigen::VectorXd lo_j = arm.lower(), hi_j = arm.upper();
    int j = 0;
    for (auto& f : robot.chain) {
      if (f.type == format::FrameType::kFixed) continue;
      const double half = 0.5 * (hi_j[j] - lo_j[j]);
      f.gain = std::max(spread(j), 0.02 * half);
      ++j;
    }
  }
  m.chain = robot.chain;
  m.arm = robot.kind;
  m.arm_points = robot.points;
  m.ik_iterations = iters;
  m.ik_damping = damping;
  std::string g = "GRP gains (rad or m):";
  for (const auto& f : robot.chain)
    if (f.type != format::FrameType::kFixed) g += " " + fmt("%.3g", f.gain);
  note(res, opt, g);
}

// GRP matrices: anchors at 0, 1 - eps, 1; SE kernel in normalised time. Mean: anchors nearly
// noise-free (the path passes through them); covariance: the anchors' variance 1e-4 leaves a
// small spread there, and 1e-6 jitter keeps the factor positive definite.
void grp_matrices(TrainedModel& m, int S) {
  const double eps = m.grp_eps;
  const double l_mean = 0.5, l_cov = 0.2, s2_mean = 1e-6, s2_anchor = 1e-4, jitter = 1e-6;
  m.grp_lengthscale = l_cov;
  m.grp_noise_var = s2_anchor;
  const double ta[3] = {0.0, 1.0 - eps, 1.0};
  Eigen::VectorXd ts(S);
  for (int t = 0; t < S; ++t) ts(t) = static_cast<double>(t) / (S - 1);
  Eigen::Matrix3d Ka;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) Ka(a, b) = se(ta[a], ta[b], l_mean) + (a == b ? s2_mean : 0.0);
  Eigen::MatrixXd kta(S, 3);
  for (int t = 0; t < S; ++t)
    for (int a = 0; a < 3; ++a) kta(t, a) = se(ts(t), ta[a], l_mean);
  Eigen::MatrixXd Wm = kta * Ka.inverse();
  // Constant prior mean = the anchors' mean: rows then sum to one (no sag toward zero).
  for (int t = 0; t < S; ++t) Wm.row(t).array() += (1.0 - Wm.row(t).sum()) / 3.0;
  m.grp_mean_weights = Wm;
  Eigen::Matrix3d Kc;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) Kc(a, b) = se(ta[a], ta[b], l_cov) + (a == b ? s2_anchor : 0.0);
  Eigen::MatrixXd kc(S, 3), Kt(S, S);
  for (int t = 0; t < S; ++t) {
    for (int a = 0; a < 3; ++a) kc(t, a) = se(ts(t), ta[a], l_cov);
    for (int u = 0; u < S; ++u) Kt(t, u) = se(ts(t), ts(u), l_cov);
  }
  Eigen::MatrixXd C = Kt - kc * Kc.inverse() * kc.transpose();
  C = 0.5 * (C + C.transpose());
  C.diagonal().array() += jitter;
  Eigen::LLT<Eigen::MatrixXd> llt(C);
  if (llt.info() != Eigen::Success) throw ModelError("internal: GRP covariance is not positive definite");
  m.grp_cov_factor = llt.matrixL();
}

// The reward's training pairs (descriptor through the preset's recognizer, robot position in the
// robot frame) at every grid step of every demo, one row each (K + 3 columns; the descriptor's
// columns past the model's clusters stay zero); res.reward_demo_pairs[i]: demo i's count.
Eigen::MatrixXd reward_pairs(TrainResult& res, const Capacities& caps) {
  const TrainedModel& m = res.model;
  const auto& demos = res.demos;
  const int n = static_cast<int>(demos.size());
  const int nk = static_cast<int>(m.clusters.size());
  std::vector<Eigen::MatrixXd> phis;
  if (!with_preset<double>(caps.name, [&](auto cfg) { phis = descriptors_for<decltype(cfg)>(m, demos); }))
    throw ModelError("unknown preset '" + caps.name + "'");
  const int Fd = caps.clusters() + 3;
  std::vector<Eigen::VectorXd> feats;
  res.reward_demo_pairs.assign(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    const Eigen::MatrixXd rx = to_robot(m, demos[static_cast<std::size_t>(i)].rx);
    const Eigen::Index len = std::min(rx.rows(), phis[static_cast<std::size_t>(i)].rows());
    for (Eigen::Index t = 0; t < len; ++t) {
      Eigen::VectorXd f = Eigen::VectorXd::Zero(Fd);
      f.head(nk) = phis[static_cast<std::size_t>(i)].row(t).transpose();
      f.tail(3) = rx.row(t).transpose();
      feats.push_back(f);
      ++res.reward_demo_pairs[static_cast<std::size_t>(i)];
    }
  }
  const int nd = static_cast<int>(feats.size());
  Eigen::MatrixXd D(nd, Fd);
  for (int i = 0; i < nd; ++i) D.row(i) = feats[static_cast<std::size_t>(i)].transpose();
  return D;
}

// Kernel DMRL reward over (descriptor, robot position): features scaled to [0, 1] by their
// range, bandwidths by Scott's rule per part, inducing points by farthest-point subsampling,
// alpha = (lambda K_UU + beta I)^-1 K_UU mu (dmrl_fit), kept in parts for the leave-one-out.
void fit_reward(TrainResult& res, const Capacities& caps, const Eigen::MatrixXd& D) {
  TrainedModel& m = res.model;
  const int n = static_cast<int>(res.demos.size());
  const int nk = static_cast<int>(m.clusters.size());
  const int K = caps.clusters();
  const int nd = static_cast<int>(D.rows()), Fd = static_cast<int>(D.cols());
  m.reward_min = D.colwise().minCoeff().transpose();
  m.reward_max = D.colwise().maxCoeff().transpose();
  Eigen::MatrixXd Ds(nd, Fd);
  for (int f = 0; f < Fd; ++f) {
    const double r = m.reward_max(f) - m.reward_min(f);
    if (r > 0)
      Ds.col(f) = ((D.col(f).array() - m.reward_min(f)) / r).matrix();
    else
      Ds.col(f).setZero();
  }
  auto scott = [&](int first, int dims) {
    double var = 0;
    for (int f = first; f < first + dims; ++f) {
      const double mu = Ds.col(f).mean();
      var += (Ds.col(f).array() - mu).square().sum() / std::max(1, nd - 1);
    }
    const double sd = std::sqrt(var / dims);
    return std::max(1e-3, sd * std::pow(static_cast<double>(nd), -1.0 / (dims + 4)));
  };
  m.reward_len_phi = scott(0, nk);
  m.reward_len_x = scott(K, 3);
  const std::vector<int> uidx = farthest_point_subsample(Ds, caps.inducing());
  const int nu = static_cast<int>(uidx.size());
  Eigen::MatrixXd U(nu, Fd);
  for (int u = 0; u < nu; ++u) U.row(u) = Ds.row(uidx[static_cast<std::size_t>(u)]);
  const Eigen::MatrixXd Kuu = dmrl_kernel(U, U, K, m.reward_len_phi, m.reward_len_x);
  Eigen::MatrixXd A = m.reward_lambda * Kuu;
  A.diagonal().array() += m.reward_beta;
  res.reward_solve = A.ldlt().solve(Kuu);
  res.reward_demo_sum.clear();
  Eigen::Index row = 0;
  for (int i = 0; i < n; ++i) {
    const int np = res.reward_demo_pairs[static_cast<std::size_t>(i)];
    res.reward_demo_sum.push_back(dmrl_kernel(U, Ds.middleRows(row, np), K, m.reward_len_phi, m.reward_len_x).rowwise().sum());
    row += np;
  }
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(nu);
  for (const auto& s : res.reward_demo_sum) mu += s;
  m.reward_alpha = res.reward_solve * (mu / nd);
  m.reward_inducing = U;
}

}  // namespace

void train_planning(TrainResult& res, const TrainOptions& opt, const Capacities& caps) {
  TrainedModel& m = res.model;
  const int S = caps.steps();
  const int iters = 40;
  const std::vector<Eigen::Vector3d> pts = robot_points(res.demos);
  RobotDescription robot = choose_robot(res, opt, caps, pts);
  place_robot(res, opt, robot, pts, iters);
  robot_paths(m, res.demos, S);
  grp_gains(res, opt, robot, S, iters);
  grp_matrices(m, S);
  const Eigen::MatrixXd D = reward_pairs(res, caps);
  fit_reward(res, caps, D);
  m.ess_fraction = opt.ess_fraction;
  m.has_planning = true;
  train_prediction(res, opt, caps);
  note(res, opt, "reward: " + std::to_string(D.rows()) + " training pairs, " + std::to_string(m.reward_inducing.rows()) +
                     " inducing points, bandwidths phi " + fmt("%.3g", m.reward_len_phi) + " x " + fmt("%.3g", m.reward_len_x));
}

}  // namespace mf::apps
