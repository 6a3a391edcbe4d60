// Lanes<T, L>: L values of T side by side, one vector register where the target has one (GCC and
// Clang vector extensions: AVX2 holds 4 doubles or 8 floats, SSE2 and NEON 2 doubles or 4 floats;
// wider than the target's registers, or without vector units (the Cortex-M7), the compiler splits
// it into registers it has or into scalars). Lanes<T, 1> is T itself, so a kernel written once
// for Lanes runs on one value as plain scalar code.
//
// For the kernels the loop vectoriser does not take (the planner's forward kinematics of several
// configurations: 21 values live across a loop over the joints, which GCC 12 scalarises): every
// operation on Lanes is the IEEE operation on each lane, in the order written, with no
// reassociation, so lane l computes the bits scalar code with the same expression computes
// (contraction into multiply-adds aside, as for scalar code: MF_DETERMINISTIC turns it off).
//
// Cost: none beyond the operations; no allocation, no state. Every function taking or returning
// Lanes is inlined at each call (always_inline), so no call passes one: GCC's note that a 32-byte
// vector changes the calling convention without AVX (-Wpsabi) does not apply; motionflow::core
// turns it off for its consumers (core/CMakeLists.txt).
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

#if defined(__GNUC__) || defined(__clang__)
#define MF_LANES_INLINE inline __attribute__((always_inline))
#else
#define MF_LANES_INLINE inline
#endif

namespace mf {

namespace lanes_detail {
template <typename T, int L>
struct Vec {
  static_assert(L > 1 && (L & (L - 1)) == 0, "a power of two lanes");
  typedef T type __attribute__((vector_size(sizeof(T) * L)));
};
template <typename T>
struct Vec<T, 1> {
  using type = T;
};
}  // namespace lanes_detail

template <typename T, int L>
using Lanes = typename lanes_detail::Vec<T, L>::type;

/// 64-bit unsigned lanes as many as the double lanes V has (V = double: std::uint64_t).
template <typename V>
using LanesBits64 = Lanes<std::uint64_t, static_cast<int>(sizeof(V) / sizeof(double))>;

/// L values from p[0 .. L-1] (any alignment). One lane (V = T) is a plain load: GCC's memcpy of
/// a float goes through an integer register on the Cortex-M7.
template <typename V, typename T>
MF_LANES_INLINE V lanes_load(const T* p) noexcept {
  if constexpr (std::is_same_v<V, T>) {
    return *p;
  } else {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
}

/// The L values to p[0 .. L-1] (one lane: a plain store).
template <typename V, typename T>
MF_LANES_INLINE void lanes_store(T* p, const V& v) noexcept {
  if constexpr (std::is_same_v<V, T>) {
    *p = v;
  } else {
    std::memcpy(p, &v, sizeof v);
  }
}

/// Every lane s (s - 0 is s for every s, -0 and NaN included).
template <typename V, typename T>
MF_LANES_INLINE V lanes_splat(T s) noexcept {
  return s - V{};
}

/// The same bits as another type of the same size (double lanes as 64-bit integer lanes).
template <typename To, typename From>
MF_LANES_INLINE To lanes_bits(const From& v) noexcept {
  static_assert(sizeof(To) == sizeof(From), "the same size");
  To t;
  std::memcpy(&t, &v, sizeof t);
  return t;
}

/// All bits set in the lanes where x < c, none elsewhere (NaN: none), as the unsigned lanes U of
/// x's size.
template <typename U, typename V, typename E>
MF_LANES_INLINE U lanes_less_mask(const V& x, E c) noexcept {
  if constexpr (std::is_arithmetic_v<V>) {
    return x < c ? ~U{0} : U{0};
  } else {
    return lanes_bits<U>(x < c);
  }
}

/// Each lane converted (rounded to nearest) to To's element type: float lanes to double and back.
template <typename To, typename From>
MF_LANES_INLINE To lanes_convert(const From& v) noexcept {
  if constexpr (std::is_arithmetic_v<To>) {
    return static_cast<To>(v);
  } else {
    return __builtin_convertvector(v, To);
  }
}

}  // namespace mf
