// Header check of gp.hpp (see CMakeLists.txt here).
#define MF_CHECK_SCALAR(T)                                                                         \
  template struct mf::GpView<T, 3>;                                                                \
  [[maybe_unused]] static const auto mf_check_gp_kernel_vector_##T = &mf::gp_kernel_vector<T, 3>; \
  [[maybe_unused]] static const auto mf_check_gp_predict_##T = &mf::gp_predict<T, 3>;
