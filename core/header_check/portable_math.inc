// Header check of portable_math.hpp (see CMakeLists.txt here): Horner's rule for each scalar, the
// lanes' exp for each scalar, the lanes' sincos on 1 and 4 double lanes.
#define MF_CHECK_SCALAR(T)                                                                                 \
  [[maybe_unused]] static T mf_check_horner_##T(T r) {                                                     \
    static constexpr T c[] = {T(1), T(2), T(3)};                                                           \
    return mf::portable_detail::horner(r, c);                                                              \
  }                                                                                                        \
  [[maybe_unused]] static void mf_check_exp_lanes_##T(const T* in, T* out) {                               \
    mf::lanes_store(out, mf::portable_exp_lanes<T, 4>(mf::lanes_load<mf::Lanes<T, 4>>(in)));             \
    out[0] = mf::portable_exp_lanes<T, 1>(in[0]);                                                          \
  }                                                                                                        \
  [[maybe_unused]] static void mf_check_sincos_lanes_##T(const double* in, double* out) {                  \
    mf::Lanes<double, 4> s, c;                                                                             \
    mf::portable_sincos_kernel(mf::lanes_load<mf::Lanes<double, 4>>(in), &s, &c);                         \
    mf::lanes_store(out, s + c);                                                                           \
    double s1, c1;                                                                                         \
    mf::portable_sincos_kernel(in[0], &s1, &c1);                                                           \
    out[0] = s1 + c1;                                                                                      \
  }
