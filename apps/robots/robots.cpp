#include "robots/robots.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>

#include <functional>
#include <map>

#include "common/bounded_read.hpp"
#include "robots_embedded.hpp"

namespace mf::apps {

namespace {

Eigen::Matrix3d rpy_matrix(double r, double p, double y) {
  // URDF: R = Rz(y) Ry(p) Rx(r).
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

RobotDescription robot_from_urdf(const std::string& xml, const std::string& source, const UrdfChainOptions& opt) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) throw ModelError(source + ": not a valid URDF (urdfdom could not parse it)");
  urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw ModelError(source + ": URDF has no root link");
  // Chain from the root to the tip link.
  std::vector<urdf::LinkConstSharedPtr> chain_links;
  if (!opt.tip.empty()) {
    urdf::LinkConstSharedPtr tip = model->getLink(opt.tip);
    if (!tip) throw ModelError(source + ": URDF has no link '" + opt.tip + "' (--tip)");
    for (urdf::LinkConstSharedPtr l = tip; l; l = l->getParent()) chain_links.insert(chain_links.begin(), l);
  } else {
    // Longest path (in moving joints, then links) from the root; first child on ties.
    std::function<std::vector<urdf::LinkConstSharedPtr>(const urdf::LinkConstSharedPtr&)> longest =
        [&](const urdf::LinkConstSharedPtr& l) {
          std::vector<urdf::LinkConstSharedPtr> best;
          int best_moving = -1;
          for (const auto& c : l->child_links) {
            auto p = longest(c);
            int moving = 0;
            for (const auto& q : p)
              if (q->parent_joint && q->parent_joint->type != urdf::Joint::FIXED) ++moving;
            if (moving > best_moving || (moving == best_moving && p.size() > best.size())) {
              best = p;
              best_moving = moving;
            }
          }
          best.insert(best.begin(), l);
          return best;
        };
    chain_links = longest(root);
  }
  RobotDescription r;
  r.name = model->getName();
  r.kind = format::ArmKind::kUrdf;
  std::map<std::string, int> frame_of_link;
  for (std::size_t i = 1; i < chain_links.size(); ++i) {
    const auto& link = chain_links[i];
    const urdf::JointConstSharedPtr& j = link->parent_joint;
    ChainFrame f;
    f.name = link->name;
    f.joint_name = j->name;
    const urdf::Pose& o = j->parent_to_joint_origin_transform;
    double rr, pp, yy;
    o.rotation.getRPY(rr, pp, yy);
    f.R = rpy_matrix(rr, pp, yy);
    f.p = Eigen::Vector3d(o.position.x, o.position.y, o.position.z);
    f.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    switch (j->type) {
      case urdf::Joint::FIXED: f.type = format::FrameType::kFixed; break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS: f.type = format::FrameType::kRevolute; break;
      case urdf::Joint::PRISMATIC: f.type = format::FrameType::kPrismatic; break;
      default:
        throw ModelError(source + ": joint '" + j->name + "' is of a type a serial chain cannot hold (floating/planar)");
    }
    if (f.type != format::FrameType::kFixed) {
      // The plans name their joints (JointTrajectory.joint_names): a cut name would address no
      // joint, or another one, of the robot's controller.
      if (j->name.size() > static_cast<std::size_t>(format::kLabelBytes - 1))
        throw ModelError(source + ": joint '" + j->name + "' has a name of " + std::to_string(j->name.size()) +
                         " bytes; a model stores joint names of at most " + std::to_string(format::kLabelBytes - 1) +
                         " bytes");
      if (f.axis.norm() < 1e-9) throw ModelError(source + ": joint '" + j->name + "' has a zero axis");
      f.axis.normalize();
      if (j->type == urdf::Joint::CONTINUOUS || !j->limits) {
        f.lower = -M_PI;
        f.upper = M_PI;
      } else {
        f.lower = j->limits->lower;
        f.upper = j->limits->upper;
      }
      if (!(f.lower < f.upper)) throw ModelError(source + ": joint '" + j->name + "' has lower limit >= upper limit");
    }
    frame_of_link[link->name] = static_cast<int>(r.chain.size());
    r.chain.push_back(f);
  }
  if (r.chain.empty()) throw ModelError(source + ": URDF chain from the root has no joints");
  if (r.joints() == 0) throw ModelError(source + ": URDF chain has no moving joints");
  auto find = [&](const std::string& name, const char* what) {
    auto it = frame_of_link.find(name);
    if (it == frame_of_link.end())
      throw ModelError(source + ": link '" + name + "' (" + what + ") is not on the chain from '" + root->name + "'");
    return it->second;
  };
  // Defaults: links after the moving joints at 1/3, 1/2 (elbow) and 2/3 of the chain.
  std::vector<int> moving;
  for (int f = 0; f < static_cast<int>(r.chain.size()); ++f)
    if (r.chain[static_cast<std::size_t>(f)].type != format::FrameType::kFixed) moving.push_back(f);
  const int nm = static_cast<int>(moving.size());
  auto at = [&](double frac) { return moving[static_cast<std::size_t>(std::min(nm - 1, static_cast<int>(frac * nm)))]; };
  r.points[0] = opt.hand.empty() ? static_cast<int>(r.chain.size()) - 1 : find(opt.hand, "hand");
  r.points[1] = opt.wrist.empty() ? at(2.0 / 3.0) : find(opt.wrist, "wrist");
  r.points[2] = opt.elbow.empty() ? at(0.5) : find(opt.elbow, "elbow");
  r.points[3] = opt.shoulder.empty() ? at(1.0 / 3.0) : find(opt.shoulder, "shoulder");
  return r;
}

RobotDescription robot_from_urdf_file(const std::string& path, const UrdfChainOptions& opt) {
  std::string xml, error;
  if (!read_bounded(path, kMaxUrdfBytes, &xml, &error)) throw ModelError(error + " (URDF file)");
  return robot_from_urdf(xml, path, opt);
}

const std::string& bundled_urdf(const std::string& name) {
  static const std::string baxter = kBaxterUrdf, mx = kManipulatorXUrdf;
  if (name == "baxter") return baxter;
  if (name == "manipulator-x") return mx;
  throw ModelError("unknown arm '" + name + "' (expected baxter, manipulator-x or cartesian)");
}

RobotDescription bundled_robot(const std::string& name) {
  if (name == "cartesian") return RobotDescription{};
  if (name == "baxter") {
    RobotDescription r = robot_from_urdf(bundled_urdf(name), "fixtures/robots/baxter_right_arm.urdf",
                                         {"right_hand", "right_hand", "right_lower_forearm", "right_lower_elbow",
                                          "right_lower_shoulder"});
    r.kind = format::ArmKind::kBaxter;
    r.name = "baxter";
    return r;
  }
  if (name == "manipulator-x") {
    RobotDescription r = robot_from_urdf(bundled_urdf(name), "fixtures/robots/manipulator_x_7dof.urdf",
                                         {"tool_tip", "tool_tip", "link7", "link5", "link3"});
    r.kind = format::ArmKind::kManipulatorX;
    r.name = "manipulator-x";
    return r;
  }
  bundled_urdf(name);  // throws with the list of names
  return {};
}

}  // namespace mf::apps
