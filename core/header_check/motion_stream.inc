// Header check of motion_stream.hpp (see CMakeLists.txt here).
#define MF_CHECK_SCALAR(T)             \
  template class mf::GridResampler<T, 3>; \
  [[maybe_unused]] static const auto mf_check_fir_velocity_##T = &mf::fir_velocity<T, 3>;
