// Forward kinematics, position Jacobian and position-only damped-least-squares IK of the serial
// chain stored in the model (joint origins, axes, limits; revolute, prismatic and fixed frames).
// A Cartesian model is the same chain with three prismatic joints along x, y, z.
//
// URDF convention per frame: T_f = T_{f-1} * Origin_f * Motion_f(q), Motion = Rot(axis, q) for
// revolute, Trans(axis q) for prismatic, identity for fixed; frame -1 is the robot base.
// Costs (nf frames, nj joints): forward() O(nf) (one 3x3 product per frame, one sin and cos per
// revolute joint); position_jacobian O(nj); points() and hand_jacobian() O(nj) on the chain
// folded at bind time (one 3x3 product and one sincos per joint); points_lanes the same for L
// configurations side by side (Lanes: one vector register for 4 doubles with AVX2); ik(): a
// fixed number of iterations, each hand_jacobian (the hand frame) or forward() + Jacobian, and
// one J x J Cholesky solve: deterministic cost.
// Fixed-size Eigen only: no allocation.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "motionflow/lanes.hpp"
#include "motionflow/model.hpp"
#include "motionflow/portable_math.hpp"
#include "motionflow/status.hpp"

namespace mf {

template <typename T>
struct FramePose {
  Eigen::Matrix<T, 3, 3> R = Eigen::Matrix<T, 3, 3>::Identity();
  Eigen::Matrix<T, 3, 1> p = Eigen::Matrix<T, 3, 1>::Zero();
};

/// A serial chain over arrays in the model-file layout (frame types, kChainStride values per
/// frame), with joint <-> frame indices and limits at hand. J and NF are capacities.
template <typename T, int J, int NF>
class Chain {
 public:
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using JointVec = Eigen::Matrix<T, J, 1>;
  using Jacobian = Eigen::Matrix<T, 3, J>;

  /// Binds a model's chain. kModelNoPlanning if the model has none.
  template <class Cfg>
  Status bind(const Model<Cfg>& m) noexcept {
    static_assert(Cfg::kJoints == J && Cfg::kFrames == NF, "Chain capacities differ from the model's");
    if (!m.valid || !m.has_planning) return Status::kModelNoPlanning;
    return bind(m.frame_types, m.chain, m.num_frames, m.arm_points);
  }

  /// Binds raw arrays (kept by pointer). kModelBadChain if they do not fit the capacities.
  Status bind(const std::uint32_t* types, const T* data, int num_frames, const int points[4]) noexcept {
    if (types == nullptr || data == nullptr || num_frames < 1 || num_frames > NF) return Status::kModelBadChain;
    int nj = 0;
    for (int f = 0; f < num_frames; ++f)
      if (types[f] != static_cast<std::uint32_t>(format::FrameType::kFixed)) ++nj;
    if (nj > J) return Status::kModelBadChain;
    for (int a = 0; a < 4; ++a)
      if (points[a] < 0 || points[a] >= num_frames) return Status::kModelBadChain;
    types_ = types;
    data_ = data;
    nf_ = num_frames;
    for (int a = 0; a < 4; ++a) points_[a] = points[a];
    nj_ = 0;
    for (int f = 0; f < NF; ++f) joint_of_frame_[f] = -1;
    for (int j = 0; j < J; ++j) frame_of_joint_[j] = 0;
    for (int f = 0; f < nf_; ++f)
      if (types_[f] != static_cast<std::uint32_t>(format::FrameType::kFixed)) {
        joint_of_frame_[f] = nj_;
        frame_of_joint_[nj_] = f;
        ++nj_;
      }
    fold();
    return Status::kOk;
  }

  int joints() const noexcept { return nj_; }
  int frames() const noexcept { return nf_; }
  /// Frame index of arm point a: 0 hand, 1 wrist, 2 elbow, 3 shoulder.
  int point_frame(int a) const noexcept { return points_[a]; }
  int hand_frame() const noexcept { return points_[0]; }
  // The origin rotation and translation of a frame's chain data (kChainR row-major, kChainP).
  static void frame_origin(const T* c, Mat3* R, Vec3* p) noexcept {
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) (*R)(r, k) = c[format::kChainR + r * 3 + k];
    *p = Vec3(c[format::kChainP], c[format::kChainP + 1], c[format::kChainP + 2]);
  }
  const T* frame_data(int f) const noexcept { return data_ + f * format::kChainStride; }
  T lower(int j) const noexcept { return frame_data(frame_of_joint_[j])[format::kChainLower]; }
  T upper(int j) const noexcept { return frame_data(frame_of_joint_[j])[format::kChainUpper]; }
  T rest(int j) const noexcept { return frame_data(frame_of_joint_[j])[format::kChainRest]; }
  T gain(int j) const noexcept { return frame_data(frame_of_joint_[j])[format::kChainGain]; }

  /// Clamps q into the joint limits (unused entries set to 0).
  void clamp_to_limits(JointVec& q) const noexcept {
    for (int j = 0; j < J; ++j) q[j] = j < nj_ ? clamp(q[j], lower(j), upper(j)) : T(0);
  }
  JointVec rest_posture() const noexcept {
    JointVec q = JointVec::Zero();
    for (int j = 0; j < nj_; ++j) q[j] = rest(j);
    return q;
  }

  /// Poses of every frame (in the robot base) at q. frames[0..frames()).
  void forward(const JointVec& q, FramePose<T>* frames) const noexcept {
    Mat3 R = Mat3::Identity();
    Vec3 p = Vec3::Zero();
    for (int f = 0; f < nf_; ++f) {
      const T* c = frame_data(f);
      Mat3 Ro;
      Vec3 po;
      frame_origin(c, &Ro, &po);
      p = p + R * po;
      R = R * Ro;
      const int j = joint_of_frame_[f];
      if (j >= 0) {
        const Vec3 a(c[format::kChainAxis], c[format::kChainAxis + 1], c[format::kChainAxis + 2]);
        if (types_[f] == static_cast<std::uint32_t>(format::FrameType::kRevolute)) {
          R = R * axis_rotation(a, q[j]);
        } else {
          p = p + R * (a * q[j]);
        }
      }
      frames[f].R = R;
      frames[f].p = p;
    }
  }

  /// The four arm points (0 hand, 1 wrist, 2 elbow, 3 shoulder; point_frame(a)'s origins) at q,
  /// in the robot base: what forward() gives for those frames, within rounding (about 1e-15 m
  /// for a 1 m arm), from the folded chain (see fold()): per joint one 3x3 times 3x3 product, a
  /// translation and a rotation about z (one portable_sincos_kernel), then one offset per point.
  /// The same bits as lane 0 of points_lanes (one code path).
  void points(const T* q, T out[4][3]) const noexcept {
    T o[4][3][1];
    points_lanes<1>(reinterpret_cast<const T(*)[J]>(q), o);
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 3; ++c) out[a][c] = o[a][c][0];
  }

  /// points() for L configurations at once (q[l], l < L; out[a][c][l]): the chain's values are
  /// Lanes<T, L> (lanes.hpp: one vector register on AVX2 for 4 doubles, SSE2 and NEON for 4
  /// floats), each lane with points()'s operations in its order (the same bits), the sines and
  /// cosines by portable_sincos_kernel on double lanes. Joint angles within 2^19 pi/2 (that
  /// kernel's range; the planner's are clamped to the limits). Cost for L = 4 and 7 revolute
  /// joints: `motionflow-bench --callgrind` (docs/architecture.md "Vectorised kernels").
  template <int L>
  void points_lanes(const T (*q)[J], T (*out)[3][L]) const noexcept {
    points_lanes<L>(q, out, nullptr, nullptr);
  }

  /// The hand (point 0, point_frame(0)'s origin) and its position Jacobian at q, from the folded
  /// chain: what forward() and position_jacobian(frames, hand_frame(), Jm) give, within rounding,
  /// for about a third of their cost (ik() and velocity_ik() take it for the hand frame).
  void hand_jacobian(const JointVec& q, Vec3& hand, Jacobian& Jm) const noexcept {
    T pts[4][3][1], axis[J][3][1], origin[J][3][1];
    points_lanes<1>(reinterpret_cast<const T(*)[J]>(q.data()), pts, axis, origin);
    Jm.setZero();
    for (int c = 0; c < 3; ++c) hand[c] = pts[0][c][0];
    for (int j = 0; j <= pjoint_[0] && j < nj_; ++j) {
      const Vec3 z(axis[j][0][0], axis[j][1][0], axis[j][2][0]);
      if (revolute_[j]) {
        const Vec3 o(origin[j][0][0], origin[j][1][0], origin[j][2][0]);
        Jm.col(j) = z.cross(hand - o);
      } else {
        Jm.col(j) = z;
      }
    }
  }

 private:
  /// points_lanes, and with axis and origin not null each joint's axis and origin in the base.
  template <int L>
  void points_lanes(const T (*q)[J], T (*out)[3][L], T (*axis)[3][L], T (*origin)[3][L]) const noexcept {
    using V = Lanes<T, L>;
    using VD = Lanes<double, L>;
    const V one = lanes_splat<V>(T(1)), zero = lanes_splat<V>(T(0));
    V R[3][3];  // R[column][row]
    V p[3] = {zero, zero, zero};
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) R[c][r] = c == r ? one : zero;
    for (int a = 0; a < 4; ++a)
      if (pjoint_[a] < 0) point_at<L>(R, p, a, out);
    for (int j = 0; j < nj_; ++j) {
      T qv[L];
      for (int l = 0; l < L; ++l) qv[l] = q[l][j];
      const V qj = lanes_load<V>(qv);
      for (int r = 0; r < 3; ++r)
        p[r] += (R[0][r] * folded<L>(j, 9) + R[1][r] * folded<L>(j, 10)) + R[2][r] * folded<L>(j, 11);
      V Rn[3][3];
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
          Rn[c][r] = (R[0][r] * folded<L>(j, c) + R[1][r] * folded<L>(j, 3 + c)) + R[2][r] * folded<L>(j, 6 + c);
      if (axis != nullptr)
        for (int r = 0; r < 3; ++r) {
          lanes_store(axis[j][r], Rn[2][r]);  // the folded frame's z is the joint's axis
          lanes_store(origin[j][r], p[r]);
        }
      if (revolute_[j]) {
        VD sd, cd;
        portable_sincos_kernel(lanes_convert<VD>(qj), &sd, &cd);  // float: rounded once
        const V sn = lanes_convert<V>(sd), cs = lanes_convert<V>(cd);
        for (int r = 0; r < 3; ++r) {  // R = Rn Rz(q): columns 0 and 1 rotate, 2 stays
          R[0][r] = Rn[0][r] * cs + Rn[1][r] * sn;
          R[1][r] = Rn[1][r] * cs - Rn[0][r] * sn;
          R[2][r] = Rn[2][r];
        }
      } else {
        for (int r = 0; r < 3; ++r) {  // p += Rn z q
          p[r] += Rn[2][r] * qj;
          R[0][r] = Rn[0][r];
          R[1][r] = Rn[1][r];
          R[2][r] = Rn[2][r];
        }
      }
      if (joint_points_[j] != 0)
        for (int a = 0; a < 4; ++a)
          if ((joint_points_[j] >> a) & 1u) point_at<L>(R, p, a, out);
    }
  }

  /// Entry i of joint j's folded transform (0-8 fm_, 9-11 fp_) in every lane: for kFoldedLanes
  /// lanes read from its copy in lanes (an operand from memory, no broadcast), else broadcast.
  template <int L>
  MF_LANES_INLINE Lanes<T, L> folded(int j, int i) const noexcept {  // always inlined (lanes.hpp)
    if constexpr (L == kFoldedLanes) {
      return lanes_load<Lanes<T, L>>(folded_lanes_[j][i]);
    } else {
      return lanes_splat<Lanes<T, L>>(i < 9 ? fm_[j][i] : fp_[j][i - 9]);
    }
  }


 public:
  /// Position Jacobian of frame `e`'s origin, from poses computed by forward(). Columns of
  /// joints after e and unused columns are zero.
  void position_jacobian(const FramePose<T>* frames, int e, Jacobian& Jm) const noexcept {
    Jm.setZero();
    const Vec3 pe = frames[e].p;
    for (int j = 0; j < nj_; ++j) {
      const int f = frame_of_joint_[j];
      if (f > e) break;
      const T* c = frame_data(f);
      const Vec3 a(c[format::kChainAxis], c[format::kChainAxis + 1], c[format::kChainAxis + 2]);
      const Vec3 z = frames[f].R * a;  // the joint axis in the base (invariant under its own rotation)
      if (types_[f] == static_cast<std::uint32_t>(format::FrameType::kRevolute)) {
        Jm.col(j) = z.cross(pe - frames[f].p);
      } else {
        Jm.col(j) = z;
      }
    }
  }

  struct IkResult {
    T error = T(0);  ///< final distance to the target
    Status status = Status::kOk;
  };

  /// Position-only damped least squares toward `target` for frame `e`, from q (in/out), with a
  /// fixed number of iterations (deterministic cost); joint limits kept by clamping every step.
  /// Each step solves min |J dq - e|^2 + l^2 |dq|^2 + w^2 |dq - (q_rest - q)|^2 (J x J
  /// Cholesky): the posture weight w starts at l and falls to zero at 3/4 of the iterations, so
  /// redundancy is resolved toward the rest posture without biasing the final position.
  /// Returns the best iterate; kUnreachable if its error exceeds `tolerance` (q is then the
  /// closest pose found). For the hand frame each iteration is one hand_jacobian (`scratch` is
  /// not used), for another frame a forward() into `scratch` and its position_jacobian; a
  /// Cholesky pivot that is not positive (damping near its lower limit) falls back to Eigen's
  /// pivoted LDLT for that step.
  IkResult ik(const Vec3& target, int e, JointVec& q, int iterations, T damping, T tolerance,
              FramePose<T>* scratch) const noexcept {
    using JointMat = Eigen::Matrix<T, J, J>;
    IkResult r;
    clamp_to_limits(q);
    JointVec best = q;
    T best_err = T(-1);
    const T step_max = T(0.2) * reach_scale();
    const JointVec rest = rest_posture();
    const T fade = T(0.75) * static_cast<T>(iterations > 0 ? iterations : 1);
    Jacobian Jm;
    const bool folded = e == points_[0];  // the hand: hand_jacobian, not forward()
    for (int it = 0; it <= iterations; ++it) {
      Vec3 pe;
      if (folded) {
        hand_jacobian(q, pe, Jm);
      } else {
        forward(q, scratch);
        pe = scratch[e].p;
      }
      const Vec3 err = target - pe;
      const T en = err.norm();
      if (best_err < T(0) || en < best_err) {
        best_err = en;
        best = q;
      }
      if (it == iterations) break;
      Vec3 step = err;
      if (en > step_max) step *= step_max / en;
      if (!folded) position_jacobian(scratch, e, Jm);
      T w = T(1) - static_cast<T>(it) / fade;
      w = w > T(0) ? w * damping : T(0);
      JointMat H = Jm.transpose() * Jm;
      H.diagonal().array() += damping * damping + w * w;
      JointVec g = Jm.transpose() * step + (w * w) * (rest - q);
      for (int j = nj_; j < J; ++j) g[j] = T(0);
      JointMat Hf = H;
      if (!solve_spd(Hf, g)) g = H.ldlt().solve(g);  // a pivot not positive (damping near 0): Eigen's pivoted LDLT
      q += g;
      clamp_to_limits(q);
    }
    q = best;
    r.error = best_err;
    r.status = best_err <= tolerance ? Status::kOk : Status::kUnreachable;
    return r;
  }

  /// Damped pseudo-inverse velocity: qdot = J^T (J J^T + l^2 I)^-1 xdot at q for frame e.
  JointVec velocity_ik(const JointVec& q, int e, const Vec3& xdot, T damping, FramePose<T>* scratch) const noexcept {
    Jacobian Jm;
    if (e == points_[0]) {
      Vec3 pe;
      hand_jacobian(q, pe, Jm);
    } else {
      forward(q, scratch);
      position_jacobian(scratch, e, Jm);
    }
    Mat3 A = Jm * Jm.transpose();
    A.diagonal().array() += damping * damping;
    return Jm.transpose() * A.ldlt().solve(xdot);
  }

  /// A length scale of the arm: sum of the frame offsets (bounds the IK step).
  T reach_scale() const noexcept {
    T s = T(0);
    for (int f = 0; f < nf_; ++f) {
      const T* c = frame_data(f);
      s += std::sqrt(c[format::kChainP] * c[format::kChainP] + c[format::kChainP + 1] * c[format::kChainP + 1] +
                     c[format::kChainP + 2] * c[format::kChainP + 2]);
    }
    return s > T(0) ? s : T(1);
  }

  static Mat3 axis_rotation(const Vec3& a, T angle) noexcept {
    T s, c;
    portable_sincos(angle, &s, &c);
    const T v = T(1) - c;
    Mat3 R;
    R << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,  //
        a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,    //
        a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
    return R;
  }

 private:
  /// g = H^-1 g by a Cholesky factor of H (J x J, symmetric; the lower triangle read, H
  /// overwritten): J^3 / 6 multiply-adds, J square roots, in a fixed order. False (g unchanged)
  /// if a pivot is not positive and finite: H is not numerically positive definite.
  static bool solve_spd(Eigen::Matrix<T, J, J>& H, JointVec& g) noexcept {
    T inv[J];
    for (int k = 0; k < J; ++k) {
      T d = H(k, k);
      for (int i = 0; i < k; ++i) d -= H(k, i) * H(k, i);
      if (!(d > T(0)) || !std::isfinite(d)) return false;
      const T lkk = std::sqrt(d);
      H(k, k) = lkk;
      inv[k] = T(1) / lkk;
      for (int r = k + 1; r < J; ++r) {
        T v = H(r, k);
        for (int i = 0; i < k; ++i) v -= H(r, i) * H(k, i);
        H(r, k) = v * inv[k];
      }
    }
    JointVec y;
    for (int r = 0; r < J; ++r) {  // L y = g
      T v = g[r];
      for (int i = 0; i < r; ++i) v -= H(r, i) * y[i];
      y[r] = v * inv[r];
    }
    for (int r = J - 1; r >= 0; --r) {  // L^T x = y
      T v = y[r];
      for (int i = r + 1; i < J; ++i) v -= H(i, r) * y[i];
      y[r] = v * inv[r];
    }
    g = y;
    return true;
  }

  template <int L>
  void point_at(const Lanes<T, L> (*R)[3], const Lanes<T, L>* p, int a, T (*out)[3][L]) const noexcept {
    const T* o = poff_[a];
    for (int r = 0; r < 3; ++r) lanes_store(out[a][r], p[r] + ((R[0][r] * o[0] + R[1][r] * o[1]) + R[2][r] * o[2]));
  }

  /// Folds the chain for points() (bind time, O(nf)): the fixed frames between two joints and
  /// the next joint's origin are premultiplied into one transform, and each joint's axis a is
  /// turned into z by a rotation A_j (columns b1, b2, a: A_j^T Rot(a, q) A_j = Rot(z, q)), kept
  /// in the transforms: fm_[j] = A_(j-1)^T R_fixed A_j, fp_[j] = A_(j-1)^T p_fixed (A_(-1) = I),
  /// and each point's offset from its last joint (or the base) poff_[a] = A_k^T p_fixed.
  void fold() noexcept {
    Mat3 Aprev = Mat3::Identity();
    Mat3 Rf = Mat3::Identity();  // fixed transform accumulated since the last joint's motion
    Vec3 pf = Vec3::Zero();
    int last_joint = -1;
    for (int a = 0; a < 4; ++a) pjoint_[a] = -2;
    for (int f = 0; f < nf_; ++f) {
      const T* c = frame_data(f);
      Mat3 Ro;
      Vec3 po;
      frame_origin(c, &Ro, &po);
      pf = pf + Rf * po;
      Rf = Rf * Ro;
      const int j = joint_of_frame_[f];
      if (j >= 0) {
        Vec3 ax(c[format::kChainAxis], c[format::kChainAxis + 1], c[format::kChainAxis + 2]);
        const Vec3 e = std::fabs(ax.x()) < T(0.9) ? Vec3(T(1), T(0), T(0)) : Vec3(T(0), T(1), T(0));
        Vec3 b1 = e - e.dot(ax) * ax;
        b1 /= b1.norm();
        const Vec3 b2 = ax.cross(b1);
        Mat3 A;
        A.col(0) = b1;
        A.col(1) = b2;
        A.col(2) = ax;
        const Mat3 M = Aprev.transpose() * Rf * A;
        const Vec3 pm = Aprev.transpose() * pf;
        for (int r = 0; r < 3; ++r) {
          fp_[j][r] = pm[r];
          for (int k = 0; k < 3; ++k) fm_[j][3 * r + k] = M(r, k);
        }
        revolute_[j] = types_[f] == static_cast<std::uint32_t>(format::FrameType::kRevolute);
        Aprev = A;
        Rf = Mat3::Identity();
        pf = Vec3::Zero();
        last_joint = j;
      }
      for (int a = 0; a < 4; ++a)
        if (points_[a] == f) {
          const Vec3 o = Aprev.transpose() * pf;
          for (int r = 0; r < 3; ++r) poff_[a][r] = o[r];
          pjoint_[a] = last_joint;
        }
    }
    for (int j = 0; j < J; ++j) {
      joint_points_[j] = 0;
      for (int a = 0; a < 4; ++a)
        if (pjoint_[a] == j) joint_points_[j] |= 1u << a;
      for (int i = 0; i < 12; ++i)
        for (int l = 0; l < kFoldedLanes; ++l) folded_lanes_[j][i][l] = i < 9 ? fm_[j][i] : fp_[j][i - 9];
    }
  }

  const std::uint32_t* types_ = nullptr;
  const T* data_ = nullptr;
  int nf_ = 0;
  int points_[4] = {0, 0, 0, 0};
  int nj_ = 0;
  int joint_of_frame_[NF] = {};
  int frame_of_joint_[J] = {};
  // The folded chain (fold()): per joint its fixed rotation (row-major) and translation, its
  // kind; per point its last joint (-1: the base) and offset.
  T fm_[J][9] = {};
  T fp_[J][3] = {};
  bool revolute_[J] = {};
  int pjoint_[4] = {};
  T poff_[4][3] = {};
  std::uint32_t joint_points_[J] = {};  // bit a: point a's last joint is j
  static constexpr int kFoldedLanes = 4;  // points_lanes' lanes in the planner
  alignas(32) T folded_lanes_[J][12][kFoldedLanes] = {};  // fm_, fp_ per joint, each in every lane
};

}  // namespace mf
