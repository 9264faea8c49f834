#pragma once
// Partially saturated cells (PSM, Noble & Torczynski 1998, Int. J. Mod. Phys. C 9 1189) as a
// decorator around any collision operator of lbm/collision.hpp (OpenLB's shape: PSM wraps
// the base collision, it is not a separate lattice):
//
//   f_i <- f_i + (1 - B) Omega_i^fluid + sum_s B_s Omega_i^s
//
//   Omega^fluid = Op(f) - f   the base operator's full collision incl. Guo forcing
//   Omega_i^s   = [f_{-i} - f_{-i}^eq(rho, u)] - [f_i - f_i^eq(rho, u_s)]
//                 non-equilibrium bounce-back against the local solid velocity
//                 u_s = v + omega x r at the cell centre of particle s (the default;
//                 the Solid policy, psm_solid_collision.hpp, selects one of three)
//   B = sum_s B_s = B(eps, tau), eps = min(1, sum_s eps_s), B_s = B eps_s / sum eps.
// In fully covered cells (B = 1) Omega^s is SolidFullyCovered (psm_solid_collision.hpp:
// the policy's momentum exchange, the stress decayed) unless the coupling keeps the policy.
//
// Momentum handed to the fluid by particle s in this cell and step (lattice units):
//   dP_s = B_s sum_i c_i Omega_i^s ;   force on particle s: F_s = -dP_s (per time step).
// The fluid part conserves momentum (and with the Guo source adds F (1 - B)), Omega^s
// conserves mass exactly, so the fluid receives exactly -sum_s F_s: the momentum balance
// is exact to round-off (tests/coupling).
//
// Valid with: Bgk (the operator B(eps, tau) was derived for), Trt (B uses tau = tau_plus,
// the viscous rate; the odd rate enters only Omega^fluid) and Regularized (Omega^fluid is
// the regularized collision; Omega^s is unchanged). The NT weighting is built for BGK: with
// TRT/regularized the effective wall location in partially covered cells differs slightly
// (a few % in drag at 6-8 cells per diameter; tests/coupling quantifies it for TRT).
//
// Two kernels, one result (ParticleMap builds the tables of both):
//  * PsmDense<Op>, the stream-collide kernel for every cell, branch-free so that it
//    vectorises over the x-runs like the pure kernel: B, u_s of the cells with one entry,
//    gathered per block of 8 cells from their slots (PsmLanes); B < 0 marks a cell
//    without entries (the base operator's result is selected unchanged). The solid
//    momentum exchange goes to the lanes, and from there to the block's force partials.
//    Cells with two entries (touching or overlapping grains) have a two-entry variant of
//    it, run on the blocks that hold one (PsmDense<Op, Solid, 2>).
//  * Psm<Op>, the exact per-entry code for the cells with three or more entries
//    (B < -1.5 in the lanes):
//    psm_stream_collide_run() recomputes those cells of each 8-cell block with it while
//    their populations are in cache, before the block is stored (in place: the inputs
//    of a block are overwritten only by its store). For cells with one or two entries
//    both give the same update up to rounding: with Bgk and Trt the dense kernel computes
//    it in closed form (PsmDense::collide_linear, about half the operations), with
//    Regularized with the same operations as Psm<Op>, whose bits can still differ by the
//    FMAs GCC contracts in the vectorised loop.
// Per-entry data of Psm<Op> are cell-major (CSR over padded cell indices): entries
// [first[n], first[n] + count[n]) belong to cell n, in particle-index order (first[n] is
// only meaningful where count[n] > 0).
// Fused: the solid velocity of an entry is computed in the kernel from its particle's v and
// omega (solid_velocity), and the forces and torques are summed per particle in the same
// pass, into partials per fixed block of runs (PsmPartials): no sweep over the entries
// before or after the kernel writes or reads per-entry velocities or forces. A block's
// partials are written only by the task that runs the block, so a parallel stream-collide
// stays deterministic.
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <type_traits>
#include <cstdint>
#include <vector>

#include "core/parallel.hpp"
#include "coupling/psm_solid_collision.hpp"
#include "lbm/cell.hpp"
#include "lbm/lattice.hpp"
#include "lbm/stream_collide.hpp"

namespace softsand::coupling {

// What the kernel reads, per padded cell, per slot (one per cell-major entry) and per
// particle (all arrays owned by ParticleMap). The solid velocity of a slot is computed in
// the kernel from its particle and the offset of its cell (solid_velocity, slot_offset),
// not read from a per-slot table: the particle arrays are small (they stay in cache), no
// separate sweep over the entries writes them, and the offset costs one byte a slot (its
// periodic image) instead of three doubles. Slots 0 and 1 are sentinels for the dense
// kernel: B = -1 (no entry) and B = -2 (three or more entries: the exact per-entry code,
// Psm<Op>), both of the resting particle `particles` (u_s = 0); they are never written.
struct PsmTables {
  const std::int32_t* first = nullptr;     // per padded cell: the slot of its first entry
  const std::uint8_t* count = nullptr;     // per padded cell: its number of entries (<= 255)
  const double* b = nullptr;               // per slot: B_s
  const std::int32_t* particle = nullptr;  // per slot: its particle
  const std::uint8_t* image = nullptr;     // per slot: its cell's periodic image (psm_pack_image)
  // per particle, [0, particles]: the centre it was mapped at, in cells from the lattice
  // corner (p = (x - origin) / dx); velocity and angular velocity in lattice units (v dt/dx,
  // omega dt); index `particles` is the resting one of the sentinels
  const double* cx = nullptr;
  const double* cy = nullptr;
  const double* cz = nullptr;
  const double* vx = nullptr;
  const double* vy = nullptr;
  const double* vz = nullptr;
  const double* wx = nullptr;
  const double* wy = nullptr;
  const double* wz = nullptr;
  std::size_t particles = 0;
  std::array<int, 3> cells{};  // interior lattice size: one period along a periodic axis
};
inline constexpr std::int32_t psm_no_entry_slot = 0, psm_shared_slot = 1;
// The sentinels' B values, and the threshold between them that the kernel tests (halfway, so
// that no rounding can move a sentinel across it; real B values lie in [0, 1]).
inline constexpr double psm_no_entry_b = -1.0, psm_shared_b = -2.0, psm_shared_below = -1.5;
// Cells with B at or above psm_interior_b are fully covered (the interior of a grain; the
// margin absorbs the rounding of B_1 + B_2 in a shared cell, while a cut cell's B stays below
// 0.96 at 6 samples per axis) and take SolidFullyCovered instead of the policy when the
// coupling relaxes them; psm_interior_off as the threshold keeps the policy everywhere.
inline constexpr double psm_interior_b = 1.0 - 1e-12, psm_interior_off = 2.0;

// A slot's periodic image in one byte, 2 bits an axis (image + 1: -1, 0 or 1 periods; a
// cover never reaches further, ParticleMap refuses grains larger than a periodic box).
constexpr std::uint8_t psm_pack_image(int ix, int iy, int iz) {
  return std::uint8_t((ix + 1) | ((iy + 1) << 2) | ((iz + 1) << 4));
}
inline constexpr std::uint8_t psm_no_image = psm_pack_image(0, 0, 0);

// r = cell centre - particle centre of slot s at interior cell (i, j, k), in cells: the
// unwrapped cell (i + image n) + 1/2 - p, the operations of sphere_cover (the same bits).
// The image im is read by the caller: the dense kernel reads the lanes' image bytes first, as
// a byte load among the double gathers keeps GCC from vectorising the loop.
[[gnu::always_inline]] inline void slot_offset(const PsmTables& t, std::int32_t s, int im, int i, int j, int k,
                                               double (&r)[3]) {
  const std::size_t p = std::size_t(t.particle[s]);
  r[0] = double(i + ((im & 3) - 1) * t.cells[0]) + 0.5 - t.cx[p];
  r[1] = double(j + (((im >> 2) & 3) - 1) * t.cells[1]) + 0.5 - t.cy[p];
  r[2] = double(k + (((im >> 4) & 3) - 1) * t.cells[2]) + 0.5 - t.cz[p];
}
[[gnu::always_inline]] inline void slot_offset(const PsmTables& t, std::int32_t s, int i, int j, int k,
                                               double (&r)[3]) {
  slot_offset(t, s, t.image[s], i, j, k, r);
}

// u_s = v + omega x r of slot s (lattice units), each cross-product component one fused
// a_i b_j - round(a_j b_i): the same bits in the vectorised and the scalar code.
[[gnu::always_inline]] inline void solid_velocity(const PsmTables& t, std::int32_t s, const double (&r)[3],
                                                  double& ux, double& uy, double& uz) {
  const std::size_t p = std::size_t(t.particle[s]);
  const double rx = r[0], ry = r[1], rz = r[2];
  const double wx = t.wx[p], wy = t.wy[p], wz = t.wz[p];
  ux = t.vx[p] + std::fma(wy, rz, -(wz * ry));
  uy = t.vy[p] + std::fma(wz, rx, -(wx * rz));
  uz = t.vz[p] + std::fma(wx, ry, -(wy * rx));
}

// The hydrodynamic force and torque that one block of runs hands to each particle it
// touches (lattice units; the torque about the particle centre with r in cells), one row
// per particle in the order the block first reached it. The rows of every block, added in
// block order, are the particles' totals (ParticleMap::sum_forces): blocks are fixed ranges
// of runs, so the sums are the same bits for any thread count.
struct PsmPartials {
  std::vector<std::int32_t> particle;
  std::vector<std::array<double, 6>> sum;  // fx fy fz tx ty tz
};

// Adds entries' forces to one block's partials. row: per particle its row in the partials
// or -1 (the calling thread's scratch, all -1 again when the sink is destroyed).
class PsmForceSink {
 public:
  PsmForceSink(const PsmTables& t, PsmPartials& out, std::vector<std::int32_t>& row) : t_(t), out_(out), row_(row) {
    out_.particle.clear();
    out_.sum.clear();
  }
  PsmForceSink(const PsmForceSink&) = delete;
  PsmForceSink& operator=(const PsmForceSink&) = delete;
  ~PsmForceSink() {
    for (const std::int32_t p : out_.particle) row_[std::size_t(p)] = -1;
  }
  // Force f on a particle from a cell at offset r (slot_offset), torque r x f, added to a
  // (fx fy fz tx ty tz).
  [[gnu::always_inline]] static void accumulate(const double (&r)[3], double fx, double fy, double fz,
                                                double (&a)[6]) {
    const double x = r[0], y = r[1], z = r[2];
    a[0] += fx;
    a[1] += fy;
    a[2] += fz;
    a[3] += std::fma(y, fz, -(z * fy));
    a[4] += std::fma(z, fx, -(x * fz));
    a[5] += std::fma(x, fy, -(y * fx));
  }
  // The same for slot s, straight into its particle's row.
  void add(std::int32_t s, const double (&r)[3], double fx, double fy, double fz) {
    double a[6] = {0, 0, 0, 0, 0, 0};
    accumulate(r, fx, fy, fz, a);
    add_sum(t_.particle[s], a);
  }
  // Adds a sum of entries of particle p to its row.
  void add_sum(std::int32_t p, const double (&a)[6]) {
    std::int32_t& r = row_[std::size_t(p)];
    if (r < 0) {
      r = std::int32_t(out_.particle.size());
      out_.particle.push_back(p);
      out_.sum.push_back({0, 0, 0, 0, 0, 0});
    }
    std::array<double, 6>& row = out_.sum[std::size_t(r)];
    for (int c = 0; c < 6; ++c) row[std::size_t(c)] += a[c];
  }
  
 private:
  const PsmTables& t_;
  PsmPartials& out_;
  std::vector<std::int32_t>& row_;
};

// The dense kernel's inputs and outputs for one block of 8 consecutive cells, gathered from
// the slots before the block and scattered after it, so that the block's loop reads and
// writes contiguous lanes (it vectorises) although the slots are compact (one per entry,
// not one per lattice cell).
struct PsmLanes {
  static constexpr int width = 8;
  // the first (or only) entry of each lane's cell, and the second of two-entry cells (B = 0,
  // u_s = 0 in the others)
  double b[width], usx[width], usy[width], usz[width], fx[width], fy[width], fz[width];
  double b2[width], us2x[width], us2y[width], us2z[width], f2x[width], f2y[width], f2z[width];
  // the entries' offsets (slot_offset), for the torques of the scatter
  double rx[width], ry[width], rz[width], r2x[width], r2y[width], r2z[width];
};

// p += c_i om, with the zero components skipped at compile time (0 * om would not fold
// away under IEEE rules, and the sums must stay those of the scalar reference).
template <int i>
[[gnu::always_inline]] inline void add_momentum(double om, double& px, double& py, double& pz) {
  using lbm::cx, lbm::cy, lbm::cz;
  if constexpr (cx[i] > 0) px += om;
  if constexpr (cx[i] < 0) px -= om;
  if constexpr (cy[i] > 0) py += om;
  if constexpr (cy[i] < 0) py -= om;
  if constexpr (cz[i] > 0) pz += om;
  if constexpr (cz[i] < 0) pz -= om;
}

// Base operators and solid policies whose collisions are linear in the non-equilibrium
// (lbm::EvenOddRates, LinearSolid), for which PsmDense writes the cell's update in closed form.
template <class Op, class Solid>
concept LinearPsm = requires(const Op& op, const Solid& s) {
  { op.even_odd_rates() } -> std::convertible_to<lbm::EvenOddRates>;
  { s.linear() } -> std::convertible_to<LinearSolid>;
};

// Branch-free PSM for cells with at most Entries (1 or 2) entries: the update of Psm<Op>
// (f0 + (1 - B)(Op(f) - f0), f0 kept where B >= 1, then + B_1 Omega^s_1 (+ B_2 Omega^s_2)),
// Op(f) itself where the cell has no entry; in closed form where Op and Solid are linear
// (LinearPsm), with Psm<Op>'s operations and a select per cell otherwise. The
// two-entry variant runs only on the 8-cell blocks that hold a two-entry cell (its second
// solid equilibrium would cost every covered cell); in its single-entry lanes B_2 = 0.
template <class Op, class Solid = SolidNebb, int Entries = 1>
struct PsmDense {
  static_assert(Entries == 1 || Entries == 2);
  Op base;
  PsmTables t;
  Solid solid{};
  // The block being computed (psm_stream_collide_run): cell n is lane n - lane0.
  PsmLanes* lanes = nullptr;
  Index lane0 = 0;
  SolidFullyCovered interior{};
  double interior_from = psm_interior_b;  // psm_interior_off: the policy in every cell

  // The slot of the first entry the dense kernel reads for padded cell n (the sentinels for
  // none and for three or more).
  [[gnu::always_inline]] std::int32_t slot(Index n) const {
    const std::int32_t m = t.count[n];
    return m == 1 || m == 2 ? t.first[n] : (m == 0 ? psm_no_entry_slot : psm_shared_slot);
  }

  template <bool Forced>
  [[gnu::always_inline]] void collide(lbm::Cell& c) const {
    if constexpr (LinearPsm<Op, Solid>) collide_linear<Forced>(c);
    else collide_whole<Forced>(c);
  }

  // The update in closed form (Bgk, Trt with any solid policy). Per pair (i, o), with the
  // pair's even and odd non-equilibria e, a and the solid's equilibrium against the fluid's,
  // dE_s, dO_s (psm_solid_collision.hpp), the fluid part relaxes e at the even rate and a at
  // the odd rate, and each entry s adds B_s times its policy's linear Omega^s:
  //   f_i + f_o moves by 2 [(B c_en - wf r_e) e + sum_s B_s c_es dE_s]   (+ Guo, weighted wf)
  //   f_i - f_o moves by 2 [(B c_on - wf r_o) a + sum_s B_s c_os dO_s]
  // (B = sum_s B_s; wf = 1 - B where B < 1, 0 where B >= 1; wf = 1 and no entry where the
  // cell has none; the coefficients c are the fully covered rule's where B is). It is
  // collide_whole's arithmetic regrouped, about half the operations: the fluid collision is
  // not formed and then blended, and e and a serve the fluid, the policy and the interior
  // rule alike. So the bits differ from collide_whole's and the per-entry code's by rounding
  // (tests/coupling/test_psm_fused.cpp holds them within 1e-15).
  template <bool Forced>
  [[gnu::always_inline]] void collide_linear(lbm::Cell& c) const {
    using namespace softsand::lbm;
    const Index l = c.n - lane0;
    const double b1 = lanes->b[l];
    double bs = b1, b2 = 0;
    if constexpr (Entries == 2) {
      b2 = lanes->b2[l];  // 0 in the lanes without a second entry
      bs = b1 + b2;
    }
    const bool full = bs >= interior_from, fluid_part = bs < 1.0, none = bs < 0.0;
    const LinearSolid policy = solid.linear(), inside = interior.linear();
    const double c_es = bit_select(full, inside.even_solid, policy.even_solid);
    const double c_en = bit_select(full, inside.even_neq, policy.even_neq);
    const double c_os = bit_select(full, inside.odd_solid, policy.odd_solid);
    const double c_on = bit_select(full, inside.odd_neq, policy.odd_neq);
    const double wf = bit_select(none, 1.0, bit_select(fluid_part, 1.0 - bs, 0.0));
    const double w1 = bit_select(none, 0.0, b1), wb = bit_select(none, 0.0, bs);
    const EvenOddRates rate = base.even_odd_rates();
    const double ke = wb * c_en - wf * rate.even, ka = wb * c_on - wf * rate.odd;
    const double ke1 = w1 * c_es, ka1 = w1 * c_os;
    // entry s's momentum from a pair: c_i (Omega_i - Omega_o) B_s = c_i 2 B_s (c_os dO_s + c_on a)
    const double m1s = 2.0 * w1 * c_os, m1n = 2.0 * w1 * c_on;
    [[maybe_unused]] const double ke2 = b2 * c_es, ka2 = b2 * c_os, m2s = 2.0 * b2 * c_os, m2n = 2.0 * b2 * c_on;
    [[maybe_unused]] const double kp = wf * (1.0 - 0.5 * rate.even), km = wf * (1.0 - 0.5 * rate.odd);
    [[maybe_unused]] const double uF = c.ux * c.Fx + c.uy * c.Fy + c.uz * c.Fz;
    const double rho = c.rho, ux = c.ux, uy = c.uy, uz = c.uz;
    const double u1x = lanes->usx[l], u1y = lanes->usy[l], u1z = lanes->usz[l];
    const double usq = 1.5 * (ux * ux + uy * uy + uz * uz), usq1 = 1.5 * (u1x * u1x + u1y * u1y + u1z * u1z);
    [[maybe_unused]] double u2x = 0, u2y = 0, u2z = 0, usq2 = 0;
    if constexpr (Entries == 2) {
      u2x = lanes->us2x[l];
      u2y = lanes->us2y[l];
      u2z = lanes->us2z[l];
      usq2 = 1.5 * (u2x * u2x + u2y * u2y + u2z * u2z);
    }
    {  // the rest direction: even only, no momentum
      const double wr = w[0] * rho, f0 = c.f[0];
      const double even = wr * -usq;
      double d = ke * ((f0 - wr) - even) + ke1 * (wr * -usq1 - even);
      if constexpr (Entries == 2) d += ke2 * (wr * -usq2 - even);
      if constexpr (Forced) d += kp * w[0] * (-3.0 * uF);
      c.f[0] = f0 + d;
    }
    double px = 0, py = 0, pz = 0, p2x = 0, p2y = 0, p2z = 0;
    static_for<9>([&](auto I) {
      constexpr int i = I + 1, o = opposite(i);
      const double wr = w[i] * rho, wr3 = 3.0 * wr;
      const double cu = cdot<i>(ux, uy, uz), c1 = cdot<i>(u1x, u1y, u1z);
      const double even = wr * (4.5 * cu * cu - usq), odd = wr3 * cu;
      const double dE1 = wr * (4.5 * c1 * c1 - usq1) - even, dO1 = wr3 * c1 - odd;
      const double fi = c.f[i], fo = c.f[o];
      const double e = (0.5 * (fi + fo) - wr) - even, a = 0.5 * (fi - fo) - odd;
      double de = ke * e + ke1 * dE1, da = ka * a + ka1 * dO1;
      add_momentum<i>(m1s * dO1 + m1n * a, px, py, pz);
      if constexpr (Entries == 2) {
        const double c2 = cdot<i>(u2x, u2y, u2z);
        const double dE2 = wr * (4.5 * c2 * c2 - usq2) - even, dO2 = wr3 * c2 - odd;
        de += ke2 * dE2;
        da += ka2 * dO2;
        add_momentum<i>(m2s * dO2 + m2n * a, p2x, p2y, p2z);
      }
      if constexpr (Forced) {
        const double cF = cdot<i>(c.Fx, c.Fy, c.Fz);
        de += kp * w[i] * (9.0 * cu * cF - 3.0 * uF);
        da += km * w[i] * 3.0 * cF;
      }
      c.f[i] = fi + (de + da);
      c.f[o] = fo + (de - da);
    });
    store_forces(l, px, py, pz, p2x, p2y, p2z);
  }

  // With whole arrays (Regularized, whose collision needs every population's moments first).
  template <bool Forced>
  [[gnu::always_inline]] void collide_whole(lbm::Cell& c) const {
    using namespace softsand::lbm;
    const Index l = c.n - lane0;
    const double b1 = lanes->b[l];
    double f0[Q], om1[Q], om2[Entries == 2 ? Q : 1];
    static_for<Q>([&](auto I) { f0[I] = c.f[I]; });
    EquilibriumParts fl, so;
    equilibrium_parts(c.rho, c.ux, c.uy, c.uz, fl);
    equilibrium_parts(c.rho, lanes->usx[l], lanes->usy[l], lanes->usz[l], so);
    double bs = b1, b2 = 0;
    if constexpr (Entries == 2) {
      b2 = lanes->b2[l];
      bs = b1 + b2;  // the exact code's sum (0 + B_1) + B_2, the same bits
    }
    const bool full = bs >= interior_from;
    solid_omegas(solid, interior, full, f0, fl, so, om1);
    if constexpr (Entries == 2) {
      EquilibriumParts so2;
      equilibrium_parts(c.rho, lanes->us2x[l], lanes->us2y[l], lanes->us2z[l], so2);
      solid_omegas(solid, interior, full, f0, fl, so2, om2);
    }
    base.template collide<Forced>(c);  // c.f = Op(f)
    const double wf = 1.0 - bs;
    const bool fluid_part = bs < 1.0, none = bs < 0.0;
    double px = 0, py = 0, pz = 0, p2x = 0, p2y = 0, p2z = 0;
    static_for<Q>([&](auto I) {
      constexpr int i = I;
      const double blend = f0[i] + wf * (c.f[i] - f0[i]);
      const double fl_i = bit_select(fluid_part, blend, f0[i]);
      const double om = b1 * om1[i];
      double fs = fl_i + om;
      add_momentum<i>(om, px, py, pz);
      if constexpr (Entries == 2) {
        const double om_2 = b2 * om2[i];
        fs += om_2;
        add_momentum<i>(om_2, p2x, p2y, p2z);
      }
      c.f[i] = bit_select(none, c.f[i], fs);
    });
    store_forces(l, px, py, pz, p2x, p2y, p2z);
  }

  [[gnu::always_inline]] void store_forces(Index l, double px, double py, double pz, double p2x, double p2y,
                                           double p2z) const {
    lanes->fx[l] = -px;
    lanes->fy[l] = -py;
    lanes->fz[l] = -pz;
    if constexpr (Entries == 2) {
      lanes->f2x[l] = -p2x;
      lanes->f2y[l] = -p2y;
      lanes->f2z[l] = -p2z;
    }
  }
};

template <class Op, class Solid = SolidNebb>
struct Psm {
  Op base;
  PsmTables t;
  Solid solid{};
  PsmForceSink* sink = nullptr;  // the block's force partials (psm_stream_collide_run)
  std::array<int, 3> at{};       // the interior coordinates of the cell computed next (its caller's)
  SolidFullyCovered interior{};
  double interior_from = psm_interior_b;  // as in PsmDense

  template <bool Forced>
  [[gnu::always_inline]] void collide(lbm::Cell& c) const {
    using namespace softsand::lbm;
    const std::int32_t b = t.first[c.n], e = b + std::int32_t(t.count[c.n]);
    if (t.count[c.n] == 0) {
      base.template collide<Forced>(c);
      return;
    }
    partial<Forced>(c, b, e);
  }

  // Adds B_s Omega^s of entry k to c.f (pre-collision f0, fluid equilibrium parts fl; the
  // fully covered cell's Omega^s if full) and hands minus the momentum it gives the fluid to
  // the sink as the entry's force.
  [[gnu::always_inline]] void solid_part(lbm::Cell& c, const double (&f0)[lbm::Q], const EquilibriumParts& fl,
                                          std::int32_t k, const std::array<int, 3>& at, bool full) const {
    using namespace softsand::lbm;
    double r[3], usx, usy, usz, om_s[Q];
    slot_offset(t, k, at[0], at[1], at[2], r);
    solid_velocity(t, k, r, usx, usy, usz);
    EquilibriumParts so;
    equilibrium_parts(c.rho, usx, usy, usz, so);
    solid_omegas(solid, interior, full, f0, fl, so, om_s);
    const double bs = t.b[k];
    double px = 0, py = 0, pz = 0;
    static_for<Q>([&](auto I) {
      constexpr int i = I;
      const double om = bs * om_s[i];
      c.f[i] += om;
      add_momentum<i>(om, px, py, pz);
    });
    sink->add(k, r, -px, -py, -pz);
  }

  template <bool Forced>
  [[gnu::noinline]] void partial(lbm::Cell& c, std::int32_t b, std::int32_t e) const {
    using namespace softsand::lbm;
    double f0[Q];
    static_for<Q>([&](auto I) { f0[I] = c.f[I]; });
    EquilibriumParts fl;
    equilibrium_parts(c.rho, c.ux, c.uy, c.uz, fl);
    double btot = 0;
    for (std::int32_t k = b; k < e; ++k) btot += t.b[k];
    if (btot < 1.0) {  // fully covered cells (B = 1) skip the fluid collision: its weight is 0
      base.template collide<Forced>(c);  // c.f = Op(f)
      const double wf = 1.0 - btot;
      static_for<Q>([&](auto I) { c.f[I] = f0[I] + wf * (c.f[I] - f0[I]); });
    }
    const bool full = btot >= interior_from;
    for (std::int32_t k = b; k < e; ++k) solid_part(c, f0, fl, k, at, full);
  }
};

// The exact per-entry code for cell n at interior coordinates at (three or more entries) into
// c: stream, moments, Psm.
template <class S, class Op, class Solid, class Force>
[[gnu::noinline]] void psm_exact_cell(const lbm::StepSlots<S>& k, Index n, const std::array<int, 3>& at,
                                      Psm<Op, Solid>& exact, const Force& force, lbm::Cell& c) {
  exact.at = at;
  lbm::update_cell(k, n, exact, force, c);
}

// lbm::stream_collide_run for the PSM, in place: blocks of 8 cells go through the dense
// kernel into a local block (the loop vectorises; its B and u_s gathered into lanes first,
// u_s computed from the slot's particle and offset, the forces of the cells with one or two
// entries handed to the sink after; the two-entry variant where the block has a two-entry
// cell, the base operator alone where no cell has an entry), the cells with three or more
// entries (B < psm_shared_below) are computed again with
// the exact per-entry code (their input slots are still untouched: the block is stored only
// after), then the block is stored. [[gnu::flatten]]: the PSM kernel makes the loop body
// too large for GCC's inlining limits, and the base operators' static_for bodies would
// become calls (no vectorisation).
template <class S, class Op, class Solid, class Force>
[[gnu::flatten]] void psm_stream_collide_run(const lbm::StepSlots<S>& slots, Index begin, Index end,
                                             const std::array<int, 3>& at, const PsmDense<Op, Solid>& dense,
                                             const Psm<Op, Solid>& exact_op, const Force& force, PsmForceSink& sink) {
  using namespace softsand::lbm;
  const StepSlots<S> k = slots;  // a local copy: the pointers stay in registers
  PsmLanes lanes;
  PsmDense<Op, Solid, 1> one = dense;
  one.lanes = &lanes;
  PsmDense<Op, Solid, 2> two{dense.base, dense.t, dense.solid, &lanes, 0, dense.interior, dense.interior_from};
  Psm<Op, Solid> exact = exact_op;
  exact.sink = &sink;
  const PsmTables& t = dense.t;
  // Which variant a block of cells needs: the base operator alone where no cell has an
  // entry (open fluid), the two-entry one where a cell has two.
  enum class Kind { fluid, one, pairs };
  // at: the interior coordinates of cell `begin`; cell n of the run is at[0] + (n - begin).
  // First the lanes' slots (the second entry's, or the no-entry sentinel), then B, r and u_s
  // of all lanes in loops of their own, which vectorise (gathers by slot and particle; in
  // scalar code this gather took 21% of the kernel's perf samples in bench coupled).
  const auto lanes_of = [&](const std::int32_t (&slot)[PsmLanes::width], const std::int32_t (&image)[PsmLanes::width],
                            int i0, int len, double (&b)[PsmLanes::width],
                            double (&rx)[PsmLanes::width], double (&ry)[PsmLanes::width],
                            double (&rz)[PsmLanes::width], double (&ux)[PsmLanes::width],
                            double (&uy)[PsmLanes::width], double (&uz)[PsmLanes::width]) {
#pragma GCC ivdep
    for (int l = 0; l < len; ++l) {
      double r[3];
      slot_offset(t, slot[l], image[l], i0 + l, at[1], at[2], r);
      b[l] = t.b[slot[l]];
      rx[l] = r[0];
      ry[l] = r[1];
      rz[l] = r[2];
      solid_velocity(t, slot[l], r, ux[l], uy[l], uz[l]);
    }
  };
  // A whole block of open fluid needs only its B (the no-entry sentinel's, which the exact-code
  // test reads); a run's last, partial block always has every lane set (its cells go through
  // the one-entry variant).
  const auto gather = [&](Index n, int len, bool whole_block) {
    bool pairs = false, empty = true;
    std::int32_t first[PsmLanes::width], second[PsmLanes::width], im1[PsmLanes::width], im2[PsmLanes::width];
    for (int l = 0; l < len; ++l) {
      const std::int32_t m = t.count[n + l];
      first[l] = dense.slot(n + l);
      second[l] = m == 2 ? first[l] + 1 : psm_no_entry_slot;
      im1[l] = t.image[first[l]];
      im2[l] = t.image[second[l]];
      empty = empty && m == 0;
      pairs = pairs || m == 2;
    }
    if (empty && whole_block) {
      for (int l = 0; l < len; ++l) lanes.b[l] = psm_no_entry_b;
      return Kind::fluid;
    }
    const int i0 = at[0] + int(n - begin);
    lanes_of(first, im1, i0, len, lanes.b, lanes.rx, lanes.ry, lanes.rz, lanes.usx, lanes.usy, lanes.usz);
    if (pairs) {
      // The sentinel's u_s is +0 (a particle at rest): the value of a lane without a second entry.
      lanes_of(second, im2, i0, len, lanes.b2, lanes.r2x, lanes.r2y, lanes.r2z, lanes.us2x, lanes.us2y, lanes.us2z);
      for (int l = 0; l < len; ++l)
        if (second[l] == psm_no_entry_slot) lanes.b2[l] = 0;
    } else {
      for (int l = 0; l < len; ++l) lanes.b2[l] = lanes.us2x[l] = lanes.us2y[l] = lanes.us2z[l] = 0;
    }
    return empty ? Kind::fluid : pairs ? Kind::pairs : Kind::one;
  };
  // The forces of consecutive entries of one particle (a grain's chord along the run) are
  // summed here, in registers, and added to its row when the particle changes: one row
  // update per chord, not per entry (perf: the per-entry row update cost what the separate
  // force sweep had cost).
  std::int32_t chord = -1;
  double chord_sum[6] = {0, 0, 0, 0, 0, 0};
  const auto flush = [&] {
    if (chord < 0) return;
    sink.add_sum(chord, chord_sum);
    for (double& v : chord_sum) v = 0;
    chord = -1;
  };
  const auto put = [&](std::int32_t s, double rx, double ry, double rz, double fx, double fy, double fz) {
    const std::int32_t p = t.particle[s];
    if (p != chord) {
      flush();
      chord = p;
    }
    PsmForceSink::accumulate({rx, ry, rz}, fx, fy, fz, chord_sum);
  };
  const auto scatter = [&](Index n, int len) {
    for (int l = 0; l < len; ++l) {
      const std::int32_t m = t.count[n + l];
      if (m == 1 || m == 2)
        put(t.first[n + l], lanes.rx[l], lanes.ry[l], lanes.rz[l], lanes.fx[l], lanes.fy[l], lanes.fz[l]);
      if (m == 2)
        put(t.first[n + l] + 1, lanes.r2x[l], lanes.r2y[l], lanes.r2z[l], lanes.f2x[l], lanes.f2y[l], lanes.f2z[l]);
    }
  };
  // The dense kernel over the 8 cells of a full block into out.
  const auto dense_block = [&](const auto& op, Index n, double (&out)[Q][PsmLanes::width]) {
    if constexpr (std::is_same_v<S, float>) {
      // Single: the block's inputs decoded into double lanes first, in a loop of their own,
      // so that the collision loop reads doubles as in double precision.
      double in[Q][PsmLanes::width];
      static_for<Q>([&](auto I) {
        const float* src = k.in[I] + n;
        for (int l = 0; l < PsmLanes::width; ++l) in[I][l] = StepSlots<S>::Codec::decode(src[l], I);
      });
#pragma GCC ivdep
      for (int l = 0; l < PsmLanes::width; ++l) {
        Cell c;
        static_for<Q>([&](auto I) { c.f[I] = in[I][l]; });
        collide_cell(n + l, op, force, c);
        static_for<Q>([&](auto I) { out[I][l] = c.f[I]; });
      }
    } else {
#pragma GCC ivdep
      for (int l = 0; l < PsmLanes::width; ++l) {
        Cell c;
        update_cell(k, n + l, op, force, c);
        static_for<Q>([&](auto I) { out[I][l] = c.f[I]; });
      }
    }
  };
  Index n = begin;
  for (; n + PsmLanes::width <= end; n += PsmLanes::width) {
    const Kind kind = gather(n, PsmLanes::width, true);
    double out[Q][PsmLanes::width];
    one.lane0 = two.lane0 = n;
    switch (kind) {
      case Kind::fluid: dense_block(dense.base, n, out); break;  // no entry: the base operator
      case Kind::pairs: dense_block(two, n, out); break;
      case Kind::one: dense_block(one, n, out); break;
    }
    if (kind != Kind::fluid) scatter(n, PsmLanes::width);
    for (int l = 0; l < PsmLanes::width; ++l) {
      if (!(lanes.b[l] < psm_shared_below)) continue;
      Cell c;
      psm_exact_cell(k, n + l, {at[0] + int(n + l - begin), at[1], at[2]}, exact, force, c);
      static_for<Q>([&](auto I) { out[I][l] = c.f[I]; });
    }
    static_for<Q>([&](auto I) {
      S* d = k.out[I] + n;
      for (int l = 0; l < PsmLanes::width; ++l) d[l] = StepSlots<S>::Codec::encode(out[I][l], I);
    });
  }
  if (n < end) {
    const int len = int(end - n);
    const Kind kind = gather(n, len, false);
    one.lane0 = two.lane0 = n;
    for (int l = 0; l < len; ++l) {
      Cell c;
      if (lanes.b[l] < psm_shared_below)
        psm_exact_cell(k, n + l, {at[0] + int(n + l - begin), at[1], at[2]}, exact, force, c);
      else if (kind == Kind::pairs)
        update_cell(k, n + l, two, force, c);
      else
        update_cell(k, n + l, one, force, c);
      store_cell(k, n + l, c.f);
    }
    scatter(n, len);
  }
  flush();
}

// lbm::stream_collide with psm_stream_collide_run, for the lattice's storage (double or
// float, chosen once per step). The runs are split into fixed blocks (of about 8192 cells,
// the pure kernel's grain), each with its own force partials (partials[block]): which
// block a cell belongs to never depends on the thread count.
template <class Op, class Solid, class Force>
void psm_stream_collide(lbm::Lattice& lat, const PsmDense<Op, Solid>& op, const Psm<Op, Solid>& exact,
                        const Force& force, std::vector<PsmPartials>& partials) {
  using namespace softsand::lbm;
  lat.with_storage([&](auto tag) {
    const StepSlots<typename decltype(tag)::type> slots(lat);
    const std::vector<Run>& runs = lat.runs();
    const std::size_t per_block = std::max<std::size_t>(1, 8192 / std::size_t(std::max(1, lat.size().nx)));
    const std::size_t blocks = (runs.size() + per_block - 1) / per_block;
    partials.resize(blocks);
    const std::size_t particles = op.t.particles;
    parallel_for(
        blocks,
        [&](std::size_t b) {
          thread_local std::vector<std::int32_t> row;
          if (row.size() < particles + 1) row.resize(particles + 1, -1);
          PsmForceSink sink(op.t, partials[b], row);
          const std::size_t r_end = std::min(runs.size(), (b + 1) * per_block);
          for (std::size_t r = b * per_block; r < r_end; ++r)
            psm_stream_collide_run(slots.for_run(runs[r]), runs[r].begin, runs[r].end, lat.coords(runs[r].begin), op,
                                   exact, force, sink);
        },
        1);
  });
}

}  // namespace softsand::coupling
