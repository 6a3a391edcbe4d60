// Header check of portable_math.hpp (see CMakeLists.txt here): Horner's rule for each scalar.
#define MF_CHECK_SCALAR(T)                                                                                 \
  [[maybe_unused]] static T mf_check_horner_##T(T r) {                                                     \
    static constexpr T c[] = {T(1), T(2), T(3)};                                                           \
    return mf::portable_detail::horner(r, c);                                                              \
  }
