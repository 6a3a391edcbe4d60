// Header check of math.hpp (see CMakeLists.txt here).
#define MF_CHECK_SCALAR(T)                                                                             \
  [[maybe_unused]] static const auto mf_check_sqr_##T = &mf::sqr<T>;                                   \
  [[maybe_unused]] static const auto mf_check_all_finite_##T = &mf::all_finite<T>;                     \
  [[maybe_unused]] static const auto mf_check_clamp_##T = &mf::clamp<T>;                               \
  [[maybe_unused]] static const auto mf_check_softmax_##T = &mf::softmax<T>;                           \
  [[maybe_unused]] static const auto mf_check_argmax_##T = &mf::argmax<T>;                             \
  [[maybe_unused]] static const auto mf_check_cholesky_packed_##T = &mf::cholesky_packed<T>;           \
  [[maybe_unused]] static const auto mf_check_cholesky_solve_packed_##T = &mf::cholesky_solve_packed<T>;
