// Robot descriptions for the trainer: URDF files (urdfdom) and the bundled arms.
// Desktop only. Throws ModelError with the file and the problem.
#pragma once

#include <string>

#include "train/planning_train.hpp"

namespace mf::apps {

/// Options for extracting the planning chain from a URDF: the chain runs from the root link to
/// `tip`; the four arm points are links on that chain. Empty names = defaults: tip = the end of
/// the longest root-to-leaf chain; hand = tip, shoulder/elbow/wrist = the links after the first,
/// middle and last thirds of the chain's joints.
struct UrdfChainOptions {
  std::string tip, hand, wrist, elbow, shoulder;
};

RobotDescription robot_from_urdf(const std::string& xml, const std::string& source, const UrdfChainOptions& opt = {});
RobotDescription robot_from_urdf_file(const std::string& path, const UrdfChainOptions& opt = {});

/// "baxter" (right arm) or "manipulator-x" (7-DoF), from the URDFs in fixtures/robots/ (compiled
/// into the tools); "cartesian" returns an empty description (the trainer spans the data).
RobotDescription bundled_robot(const std::string& name);

/// The bundled URDF text of an arm (for `motionflow inspect` and tests).
const std::string& bundled_urdf(const std::string& name);

}  // namespace mf::apps
