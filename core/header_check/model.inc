// Header check of model.hpp (see CMakeLists.txt here).
#define MF_CHECK_PRESET(Cfg, Tag)   \
  template struct mf::Model<Cfg>; \
  [[maybe_unused]] static const auto mf_check_load_model_##Tag = &mf::load_model<Cfg>;
