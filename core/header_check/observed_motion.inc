// Header check of observed_motion.hpp (see CMakeLists.txt here): the recognizer's track size.
#define MF_CHECK_PRESET(Cfg, Tag) \
  template class mf::ObservedMotion<Cfg::Scalar, Cfg::kDim, 2 * Cfg::kSteps>;
