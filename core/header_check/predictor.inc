// Header check of predictor.hpp (see CMakeLists.txt here).
#define MF_CHECK_PRESET(Cfg, Tag)        \
  template struct mf::Prediction<Cfg>; \
  template class mf::Predictor<Cfg>;
