// Header check of config.hpp (see CMakeLists.txt here): each preset's Config and its static_asserts.
#define MF_CHECK_PRESET(Cfg, Tag) \
  template struct mf::Config<Cfg::Scalar, Cfg::Capacity>;
