#pragma once
// The D3Q19 velocity set: 19 lattice velocities c_i, weights w_i, opposite directions.
// Ordering: 0 is rest; 1..9 are one of each pair of opposite velocities and i+9 is the
// opposite of i, so opposite(i) is arithmetic. Lattice units throughout: dx = dt = 1,
// speed of sound c_s^2 = 1/3.
#include <cstddef>
#include <utility>

namespace softsand::lbm {

inline constexpr int Q = 19;
inline constexpr double cs2 = 1.0 / 3.0;

inline constexpr int cx[Q] = {0, 1, 0, 0, 1, 1, 1, 1, 0, 0, -1, 0, 0, -1, -1, -1, -1, 0, 0};
inline constexpr int cy[Q] = {0, 0, 1, 0, 1, -1, 0, 0, 1, 1, 0, -1, 0, -1, 1, 0, 0, -1, -1};
inline constexpr int cz[Q] = {0, 0, 0, 1, 0, 0, 1, -1, 1, -1, 0, 0, -1, 0, 0, -1, 1, -1, 1};
inline constexpr double w[Q] = {1.0 / 3,  1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36,
                                1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36,
                                1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36, 1.0 / 36,
                                1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};

constexpr int opposite(int i) { return i == 0 ? 0 : (i <= 9 ? i + 9 : i - 9); }

// Calls f(std::integral_constant<int, I>{}) for I = 0..N-1, fully unrolled at compile time,
// so that c_i and w_i are constants in the body and products with zero components vanish.
template <class F, int... I>
[[gnu::always_inline]] inline void static_for_impl(F& f, std::integer_sequence<int, I...>) {
  (f(std::integral_constant<int, I>{}), ...);
}
template <int N, class F>
[[gnu::always_inline]] inline void static_for(F&& f) {
  static_for_impl(f, std::make_integer_sequence<int, N>{});
}

// x if a == +1, -x if a == -1 (a != 0).
template <int a>
[[gnu::always_inline]] inline double signed_term(double x) {
  if constexpr (a > 0) return x;
  else return -x;
}

// c_I . (x, y, z) with only the nonzero components of c_I evaluated (no 0 * x terms,
// which the compiler may not drop without -ffast-math).
template <int I>
[[gnu::always_inline]] inline double cdot(double x, double y, double z) {
  constexpr int a = cx[I], b = cy[I], c = cz[I];
  if constexpr (a != 0 && b != 0) return signed_term<a>(x) + signed_term<b>(y);
  else if constexpr (a != 0 && c != 0) return signed_term<a>(x) + signed_term<c>(z);
  else if constexpr (b != 0 && c != 0) return signed_term<b>(y) + signed_term<c>(z);
  else if constexpr (a != 0) return signed_term<a>(x);
  else if constexpr (b != 0) return signed_term<b>(y);
  else if constexpr (c != 0) return signed_term<c>(z);
  else return 0.0;
}

}  // namespace softsand::lbm
