// Header check of lanes.hpp (see CMakeLists.txt here): each helper on 1 and 4 lanes of each scalar.
#define MF_CHECK_SCALAR(T)                                                                                 \
  [[maybe_unused]] static void mf_check_lanes_##T(const T* in, T* out) {                                   \
    using V4 = mf::Lanes<T, 4>;                                                                            \
    using U4 = mf::Lanes<std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>, 4>;             \
    const V4 v = mf::lanes_load<V4>(in) + mf::lanes_splat<V4>(T(1));                                       \
    const U4 m = mf::lanes_less_mask<U4>(v, T(0));                                                         \
    mf::lanes_store(out, mf::lanes_bits<V4>(mf::lanes_bits<U4>(v) & ~m));                                  \
    mf::lanes_store(out, mf::lanes_convert<V4>(mf::lanes_convert<mf::Lanes<double, 4>>(v)));              \
    const T s = mf::lanes_load<mf::Lanes<T, 1>>(in) + mf::lanes_splat<mf::Lanes<T, 1>>(T(1));             \
    mf::lanes_store(out, mf::lanes_convert<T>(mf::lanes_convert<double>(s)));                             \
  }
