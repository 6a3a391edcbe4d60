// Kinematics of the bundled robot descriptions: zero-pose frames against the reference tables
// of shared/robots/kinematic-facts.md, Jacobian against finite differences, FK/IK round trips.
#include <catch2/catch.hpp>

#include <random>

#include "robots/robots.hpp"
#include "train/planning_train.hpp"

using Eigen::Vector3d;

namespace {
int frame_index(const mf::apps::RobotDescription& r, const std::string& name) {
  for (std::size_t i = 0; i < r.chain.size(); ++i)
    if (r.chain[i].name == name) return static_cast<int>(i);
  FAIL("no frame " << name);
  return -1;
}
}  // namespace

TEST_CASE("Baxter right arm zero-pose frames match the reference table", "[kinematics]") {
  // The whole chain down to right_gripper (the planner's chain ends at right_hand).
  mf::apps::UrdfChainOptions o;
  o.tip = "right_gripper";
  const auto r = mf::apps::robot_from_urdf(mf::apps::bundled_urdf("baxter"), "baxter", o);
  REQUIRE(r.joints() == 7);
  struct Row {
    const char* frame;
    Vector3d p;
  };
  const Row rows[] = {
      {"right_arm_mount", {0.024645, -0.219645, 0.118588}},     {"right_upper_shoulder", {0.064027, -0.259027, 0.129626}},
      {"right_lower_shoulder", {0.112818, -0.307818, 0.399976}}, {"right_upper_elbow", {0.184942, -0.379943, 0.399976}},
      {"right_lower_elbow", {0.370501, -0.565502, 0.330976}},   {"right_upper_forearm", {0.443750, -0.638751, 0.330976}},
      {"right_lower_forearm", {0.635163, -0.830166, 0.320976}}, {"right_wrist", {0.717170, -0.912173, 0.320976}},
      {"right_hand", {0.797462, -0.992465, 0.320976}},          {"right_gripper", {0.815139, -1.010142, 0.320976}},
  };
  // FK through the core chain, each frame in turn as the "hand" point.
  for (const Row& row : rows) {
    auto rr = r;
    rr.points[0] = frame_index(r, row.frame);
    mf::apps::DesktopArm arm(rr);
    const Vector3d p = arm.point(Eigen::VectorXd::Zero(7), 0);
    INFO(row.frame << ": " << p.transpose());
    CHECK((p - row.p).norm() < 2e-6);
  }
}

TEST_CASE("Manipulator-X 7-DoF zero-pose frames match the reference table", "[kinematics]") {
  const auto r = mf::apps::bundled_robot("manipulator-x");
  REQUIRE(r.joints() == 7);
  struct Row {
    const char* frame;
    Vector3d p;
  };
  const Row rows[] = {
      {"link1", {0, 0, 0.006}},           {"link2", {0.012, 0, 0.042}},         {"link3", {0.012, -0.019, 0.070}},
      {"link4", {0.012, 0, 0.1105}},      {"link5", {0.036, -0.019, 0.1745}},   {"link6", {0.100, 0, 0.1985}},
      {"link7", {0.1405, -0.019, 0.1985}}, {"link8", {0.2045, 0, 0.1985}},      {"tool_tip", {0.34553, 0, 0.1985}},
  };
  for (const Row& row : rows) {
    auto rr = r;
    rr.points[0] = frame_index(r, row.frame);
    mf::apps::DesktopArm arm(rr);
    const Vector3d p = arm.point(Eigen::VectorXd::Zero(7), 0);
    INFO(row.frame << ": " << p.transpose());
    CHECK((p - row.p).norm() < 1e-9);
  }
}

TEST_CASE("FK/IK round trips on random reachable targets", "[kinematics][ik]") {
  for (const char* name : {"baxter", "manipulator-x"}) {
    const auto r = mf::apps::bundled_robot(name);
    mf::apps::DesktopArm arm(r);
    const Eigen::VectorXd lo = arm.lower(), hi = arm.upper();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    int ok = 0, total = 0;
    double worst = 0;
    for (int k = 0; k < 100; ++k) {
      Eigen::VectorXd q(arm.joints());
      for (int j = 0; j < arm.joints(); ++j) q[j] = lo[j] + (hi[j] - lo[j]) * (0.1 + 0.8 * u(rng));
      const Vector3d target = arm.point(q, 0);
      Eigen::VectorXd q0 = Eigen::VectorXd::Zero(arm.joints());
      for (int j = 0; j < arm.joints(); ++j) q0[j] = 0.5 * (lo[j] + hi[j]);  // start mid-range
      const double err = arm.ik(target, q0, 60, 0.05 * arm.reach());
      for (int j = 0; j < arm.joints(); ++j) {
        CHECK(q0[j] >= lo[j]);
        CHECK(q0[j] <= hi[j]);
      }
      worst = std::max(worst, err / arm.reach());
      ok += err < 0.01 * arm.reach();
      ++total;
    }
    INFO(name << ": " << ok << "/" << total << " within 1% of the reach; worst " << worst);
    CHECK(ok >= 95);
  }
}

#include "motionflow/kinematics.hpp"

TEST_CASE("the position Jacobian matches finite differences of the forward kinematics", "[kinematics]") {
  for (const char* name : {"baxter", "manipulator-x"}) {
    const auto r = mf::apps::bundled_robot(name);
    std::vector<std::uint32_t> types;
    std::vector<double> data;
    for (const auto& f : r.chain) {
      types.push_back(static_cast<std::uint32_t>(f.type));
      double v[mf::format::kChainStride];
      mf::apps::pack_chain_frame(f, v);
      data.insert(data.end(), v, v + mf::format::kChainStride);
    }
    using Ch = mf::Chain<double, 7, 16>;
    Ch ch;
    const int pts[4] = {r.points[0], r.points[1], r.points[2], r.points[3]};
    REQUIRE(ch.bind(types.data(), data.data(), static_cast<int>(r.chain.size()), pts) == mf::Status::kOk);
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-1.2, 1.2);
    mf::FramePose<double> fr[16], fr2[16];
    double worst = 0;
    for (int k = 0; k < 50; ++k) {
      Ch::JointVec q;
      for (int j = 0; j < 7; ++j) q[j] = u(rng);
      ch.forward(q, fr);
      for (int a = 0; a < 4; ++a) {
        const int e = ch.point_frame(a);
        Ch::Jacobian J;
        ch.position_jacobian(fr, e, J);
        for (int j = 0; j < 7; ++j) {
          Ch::JointVec qp = q, qm = q;
          const double h = 1e-6;
          qp[j] += h;
          qm[j] -= h;
          ch.forward(qp, fr2);
          const Vector3d pp = fr2[e].p;
          ch.forward(qm, fr2);
          const Vector3d fd = (pp - fr2[e].p) / (2 * h);
          worst = std::max(worst, (fd - J.col(j)).norm());
        }
      }
    }
    INFO(name << ": worst |J - finite difference| = " << worst);
    CHECK(worst < 1e-7);
  }
}

// The trainer's IK (DesktopArm::ik) solves systems of the arm's own size. References: the core's
// Chain::ik with the arm's own joint count as its capacity, and at the 32-joint desktop capacity
// the trainer used before (its padding rows are decoupled and solve to zeros). Reachable targets:
// the same pose within rounding (1e-9 rad; seen: 1e-14). Out of reach, a redundant arm's clamped,
// damped steps are ill-conditioned and a last-bit difference can lead to another local optimum
// (seen: the core's own 7-joint chain 0.12 rad from its 32-joint chain, at a 0.05 % larger
// distance): there only the distance reached is compared (0.1 %). Every bundled arm, the
// Cartesian robot and a 12-joint arm (more joints than the SBC preset's 7).
namespace {
struct IkCase {
  Eigen::VectorXd q0;
  Vector3d target;
  int iters = 0;
  double damping = 0;
};
template <int NJ>
Eigen::VectorXd core_ik(const std::vector<std::uint32_t>& types, const std::vector<double>& data, const int pts[4],
                        const IkCase& c, double* error) {
  mf::Chain<double, NJ, 64> ch;
  REQUIRE(ch.bind(types.data(), data.data(), static_cast<int>(types.size()), pts) == mf::Status::kOk);
  std::vector<mf::FramePose<double>> scratch(64);
  typename mf::Chain<double, NJ, 64>::JointVec q = mf::Chain<double, NJ, 64>::JointVec::Zero();
  q.head(c.q0.size()) = c.q0;
  *error = ch.ik(c.target, ch.hand_frame(), q, c.iters, c.damping, 0.0, scratch.data()).error;
  for (int j = static_cast<int>(c.q0.size()); j < NJ; ++j) CHECK(q[j] == 0.0);
  return q.head(c.q0.size());
}
}  // namespace

TEST_CASE("the trainer's arm-sized IK equals the core's IK at the arm's size and at 32 joints", "[kinematics][ik]") {
  std::vector<mf::apps::RobotDescription> arms = {mf::apps::bundled_robot("baxter"), mf::apps::bundled_robot("manipulator-x"),
                                                  mf::apps::cartesian_robot(Vector3d(-1, -1, 0), Vector3d(1, 1, 1))};
  {
    mf::apps::RobotDescription r;
    r.name = "snake-12";
    r.kind = mf::format::ArmKind::kCartesian;  // the kind does not matter to the IK
    for (int j = 0; j < 12; ++j) {
      mf::apps::ChainFrame f;
      f.name = f.joint_name = "j" + std::to_string(j);
      f.type = mf::format::FrameType::kRevolute;
      f.p = Vector3d(j == 0 ? 0.0 : 0.08, 0, j == 0 ? 0.1 : 0.0);
      f.axis = j % 2 ? Vector3d::UnitY() : Vector3d::UnitZ();
      f.lower = -2.0;
      f.upper = 2.0;
      f.rest = 0.1 * (j % 3);
      r.chain.push_back(f);
    }
    mf::apps::ChainFrame tip;
    tip.name = "tip";
    tip.p = Vector3d(0.08, 0, 0);
    r.chain.push_back(tip);
    r.points = {{12, 8, 4, 1}};
    arms.push_back(r);
  }
  for (const auto& r : arms) {
    mf::apps::DesktopArm arm(r);
    std::vector<std::uint32_t> types;
    std::vector<double> data;
    for (const auto& f : r.chain) {
      types.push_back(static_cast<std::uint32_t>(f.type));
      double v[mf::format::kChainStride];
      mf::apps::pack_chain_frame(f, v);
      data.insert(data.end(), v, v + mf::format::kChainStride);
    }
    const int pts[4] = {r.points[0], r.points[1], r.points[2], r.points[3]};
    const int nj = arm.joints();
    const Eigen::VectorXd lo = arm.lower(), hi = arm.upper();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    double worst_own = 0, worst_32 = 0, worst_out = 0;
    int moved = 0;
    for (int k = 0; k < 40; ++k) {
      IkCase c;
      Eigen::VectorXd qt(nj);
      c.q0.resize(nj);
      for (int j = 0; j < nj; ++j) {
        qt[j] = lo[j] + (hi[j] - lo[j]) * (0.1 + 0.8 * u(rng));
        c.q0[j] = k % 2 ? arm.rest()[j] : lo[j] + (hi[j] - lo[j]) * u(rng);
      }
      // Reachable targets and (every fourth) one out of reach: the clamped, posture-pulled path.
      const bool out = k % 4 == 3;
      c.target = arm.point(qt, 0) * (out ? 3.0 : 1.0);
      c.iters = k % 3 ? 40 : 10;
      c.damping = 0.05 * std::max(arm.reach(), 0.1);
      Eigen::VectorXd q = c.q0;
      const double err = arm.ik(c.target, q, c.iters, c.damping);
      REQUIRE(q.size() == nj);
      double err_own = 0, err_32 = 0;
      Eigen::VectorXd q_own;
      switch (nj) {
        case 3: q_own = core_ik<3>(types, data, pts, c, &err_own); break;
        case 7: q_own = core_ik<7>(types, data, pts, c, &err_own); break;
        case 12: q_own = core_ik<12>(types, data, pts, c, &err_own); break;
        default: FAIL("no reference for " << nj << " joints");
      }
      const Eigen::VectorXd q_32 = core_ik<32>(types, data, pts, c, &err_32);
      if (out) {
        worst_out = std::max({worst_out, std::abs(err - err_own) / std::max(err_own, 1e-9), std::abs(err - err_32) / std::max(err_32, 1e-9)});
      } else {
        worst_own = std::max(worst_own, (q - q_own).cwiseAbs().maxCoeff());
        worst_32 = std::max(worst_32, (q - q_32).cwiseAbs().maxCoeff());
        CHECK(std::abs(err - err_own) <= 1e-9);
        CHECK(std::abs(err - err_32) <= 1e-9);
      }
      moved += (q - c.q0).norm() > 1e-3;
    }
    INFO(r.name << ": " << nj << " joints; reachable: worst |q - q_core(nj)| " << worst_own << " rad, |q - q_core(32)| "
                << worst_32 << " rad; out of reach: worst relative distance difference " << worst_out);
    CHECK(moved >= 30);  // the IK did work: not a comparison of unchanged starts
    CHECK(worst_own <= 1e-9);
    CHECK(worst_32 <= 1e-9);
    // Out of reach the distance has a flat minimum: IKs that differ in the last bit (Eigen's dynamic
    // vs fixed-size solves, -O2 vs -O3) can stop at slightly different distances (0.23 % seen in the
    // ASan build); 1 % still catches a trainer IK that does not minimise the same distance.
    CHECK(worst_out <= 1e-2);
  }
}
