#pragma once
// The default law (normal hertz, tangential history, cohesion none or sjkr, rolling none) on
// four contacts at once (AVX2 lanes through GCC vector extensions), for the pair pass of
// DemSystem. Each lane does the operations of HertzNormal::springs, HistoryTangential::force
// and SjkrCohesion::pair on its own contact (the Coulomb branch is a per-lane select), so a
// contact's result does not depend on the other lanes and the pass stays independent of the
// thread count. Written for the pair pass being instruction-bound (dem/README.md): ~130
// floating-point operations per touching contact, a quarter of the instructions in lanes.
#include "core/types.hpp"

#include <immintrin.h>
#include <numbers>

// Without AVX2 (a build with SOFTSAND_NATIVE=OFF, or a host without it) kAvailable is false
// and DemSystem keeps the scalar pass; these definitions are then compiled but never called,
// and GCC's note that a 32-byte vector return changes the ABI without AVX is moot.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace softsand::dem::x4 {

#if defined(__AVX2__) && defined(__FMA__)
inline constexpr bool kAvailable = true;
#else
inline constexpr bool kAvailable = false;
#endif

using V4 = double __attribute__((vector_size(32)));

inline V4 splat(Real a) { return V4{a, a, a, a}; }
inline V4 vsqrt(V4 a) { return reinterpret_cast<V4>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(a))); }
inline V4 vabs(V4 a) {  // clears the sign bit, as std::abs (also of -0)
  return reinterpret_cast<V4>(_mm256_andnot_pd(_mm256_set1_pd(-0.0), reinterpret_cast<__m256d>(a)));
}
inline V4 vmin(V4 a, V4 b) { return a < b ? a : b; }

// Rows r0..r3 of a 4 x 4 block become its columns (lane l of the result k is r_l[k]).
inline void transpose(__m256d& r0, __m256d& r1, __m256d& r2, __m256d& r3) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  r0 = _mm256_permute2f128_pd(t0, t2, 0x20);
  r1 = _mm256_permute2f128_pd(t1, t3, 0x20);
  r2 = _mm256_permute2f128_pd(t0, t2, 0x31);
  r3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// Per-lane inputs of four touching contacts (the layout of ContactKinematics, in lanes).
struct Contacts {
  V4 d0, d1, d2, r2;        // x_i - x_j (+ periodic shift) and its squared length
  V4 ri, rj, mi, mj;        // radii, masses
  V4 vr0, vr1, vr2;         // v_i - v_j
  V4 wi0, wi1, wi2, wj0, wj1, wj2;  // angular velocities
  V4 s0, s1, s2;            // tangential history xi (in: before this step)
};
// The pair's coefficients in lanes (PairCoeffs fields).
struct Coeffs {
  V4 four_thirds_y_eff, two_y_eff, eight_g_eff, damp, sqrt_st_over_sn, friction, cohesion;
};
// Per-lane outputs: force on i, en x Ft, the overlap, cri = Ri - dn/2 and the new history.
struct Results {
  V4 f0, f1, f2, t0, t1, t2, dn, cri, s0, s1, s2;
};

template <bool Cohesion>
inline Results hertz_history(const Contacts& k, const Coeffs& c, Real dt, bool update_history) {
  Results o;
  const V4 r = vsqrt(k.r2);
  const V4 radsum = k.ri + k.rj;
  const V4 msum = k.mi + k.mj;
  // One division for 1/r, 1/(Ri+Rj) and 1/(mi+mj), as the scalar pass.
  const V4 q = 1.0 / (r * radsum * msum);
  const V4 rinv = q * radsum * msum;
  const V4 e0 = k.d0 * rinv, e1 = k.d1 * rinv, e2 = k.d2 * rinv;
  const V4 deltan = radsum - r;
  const V4 cri = k.ri - 0.5 * deltan, crj = k.rj - 0.5 * deltan;
  const V4 vn = k.vr0 * e0 + k.vr1 * e1 + k.vr2 * e2;
  const V4 wr0 = cri * k.wi0 + crj * k.wj0, wr1 = cri * k.wi1 + crj * k.wj1, wr2 = cri * k.wi2 + crj * k.wj2;
  const V4 reff = k.ri * k.rj * (q * r * msum);
  const V4 meff = k.mi * k.mj * (q * r * radsum);
  // vtr = (vr - vn en) - wr x en
  const V4 vt0 = (k.vr0 - vn * e0) - (wr1 * e2 - wr2 * e1);
  const V4 vt1 = (k.vr1 - vn * e1) - (wr2 * e0 - wr0 * e2);
  const V4 vt2 = (k.vr2 - vn * e2) - (wr0 * e1 - wr1 * e0);
  // Hertz (HertzNormal::springs)
  const V4 sqrtval = vsqrt(reff * deltan);
  const V4 sn = c.two_y_eff * sqrtval;
  const V4 kn = c.four_thirds_y_eff * sqrtval;
  const V4 kt = c.eight_g_eff * sqrtval;
  const V4 gn = c.damp * vsqrt(sn * meff);
  const V4 gt = gn * c.sqrt_st_over_sn;
  const V4 fn_rep = kn * deltan - gn * vn;
  // History (HistoryTangential::force)
  V4 s0 = k.s0, s1 = k.s1, s2 = k.s2;
  if (update_history) {
    const V4 vdt = splat(dt);
    s0 += vt0 * vdt;
    s1 += vt1 * vdt;
    s2 += vt2 * vdt;
    const V4 sdot = s0 * e0 + s1 * e1 + s2 * e2;
    s0 -= sdot * e0;
    s1 -= sdot * e1;
    s2 -= sdot * e2;
  }
  const V4 ft_fric = c.friction * vabs(fn_rep);
  const V4 shr2 = s0 * s0 + s1 * s1 + s2 * s2;
  const auto limited = kt * kt * shr2 >= ft_fric * ft_fric;  // >=: see tangential_history.hpp
  const auto moving = shr2 != 0;
  // Sliding: Ft scaled to mu |Fn|, history -Ft/kt; a lane with no history carries nothing.
  const V4 a = -kt * (ft_fric / (kt * vsqrt(moving ? shr2 : splat(1.0))));
  const V4 zero = splat(0.0);
  const V4 sl0 = moving ? a * s0 : zero, sl1 = moving ? a * s1 : zero, sl2 = moving ? a * s2 : zero;
  const V4 ft0 = limited ? sl0 : -kt * s0 - gt * vt0;
  const V4 ft1 = limited ? sl1 : -kt * s1 - gt * vt1;
  const V4 ft2 = limited ? sl2 : -kt * s2 - gt * vt2;
  const auto slides = limited & moving;
  o.s0 = slides ? -sl0 / kt : s0;
  o.s1 = slides ? -sl1 / kt : s1;
  o.s2 = slides ? -sl2 / kt : s2;
  V4 fn = fn_rep;
  if constexpr (Cohesion) {  // SjkrCohesion::pair
    const V4 area = -0.25 * std::numbers::pi *
                    ((r - k.ri - k.rj) * (r + k.ri - k.rj) * (r - k.ri + k.rj) * (r + k.ri + k.rj)) * (rinv * rinv);
    fn += -c.cohesion * area;
  }
  o.f0 = fn * e0 + ft0;
  o.f1 = fn * e1 + ft1;
  o.f2 = fn * e2 + ft2;
  o.t0 = e1 * ft2 - e2 * ft1;
  o.t1 = e2 * ft0 - e0 * ft2;
  o.t2 = e0 * ft1 - e1 * ft0;
  o.dn = deltan;
  o.cri = cri;
  return o;
}

}  // namespace softsand::dem::x4

#pragma GCC diagnostic pop
