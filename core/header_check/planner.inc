// Header check of planner.hpp (see CMakeLists.txt here), and of kinematics.hpp's Chain for the
// capacities the planner uses.
#define MF_CHECK_SCALAR(T) template struct mf::Sphere<T>;
#define MF_CHECK_PRESET(Cfg, Tag)                                         \
  template class mf::Chain<Cfg::Scalar, Cfg::kJoints, Cfg::kFrames>;     \
  template struct mf::PlanRequest<Cfg>;                                 \
  template struct mf::Plan<Cfg>;                                        \
  template class mf::Planner<Cfg>;                                      \
  [[maybe_unused]] static const auto mf_check_final_pose_##Tag = &mf::final_pose<Cfg>;
