// Header check of kinematics.hpp (see CMakeLists.txt here). Chain<T, J, NF> is instantiated for
// every preset in planner.inc, with the Planner that uses it: Chain's Eigen code is most of
// this check's compile time, and in planner.cpp it is compiled once instead of twice.
#define MF_CHECK_SCALAR(T) template struct mf::FramePose<T>;
