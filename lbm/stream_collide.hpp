#pragma once
// One lattice-Boltzmann time step: boundary links, then the fused pull-stream-collide
// kernel over the runs of fluid cells, then the swap of the two population sets.
//
//   apply_boundaries(lat, force)    reads src at fluid cells, writes src at the
//                                   non-fluid end of each boundary link (and the periodic
//                                   ghost copies)
//   stream_collide(lat, op, force)  reads src_i(x - c_i) for fluid x, writes dst_i(x)
//
// Every write goes to a slot owned by one loop index, so the result is bitwise the same
// for any thread count. Op is a collision policy (collision.hpp), Force a forcing policy
// (cell.hpp). The inner loop over a run is free of branches and vectorises (SoA, unit
// stride for every direction).
#include <algorithm>
#include <cstdint>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "core/parallel.hpp"
#include "lbm/cell.hpp"
#include "lbm/lattice.hpp"

namespace softsand::lbm {

template <class Force>
void apply_boundaries(Lattice& lat, const Force& force) {
  lat.fill_periodic_ghosts();
  double* f[Q];
  Index off[Q];
  for (int i = 0; i < Q; ++i) {
    f[i] = lat.f(i);
    off[i] = lat.offset(i);
  }
  const LinkList& walls = lat.wall_links();
  parallel_for(
      walls.size(),
      [&](std::size_t l) {
        const Index n = walls.cell[l];
        const int i = walls.dir[l];
        const BoundaryCondition& bc = lat.boundary(walls.bc[l]);
        double v = f[opposite(i)][n];
        if (bc.kind == BoundaryKind::moving_wall) {
          double rho = 0;
          for (int q = 0; q < Q; ++q) rho += f[q][n];
          const double cu = cx[i] * bc.u[0] + cy[i] * bc.u[1] + cz[i] * bc.u[2];
          v += 6.0 * w[i] * rho * cu;
        }
        f[i][n - off[i]] = v;
      },
      1024);
  const LinkList& press = lat.pressure_links();
  const Index px = lat.px();
  parallel_for(
      press.size(),
      [&](std::size_t l) {
        const int i = press.dir[l];
        const BoundaryCondition& bc = lat.boundary(press.bc[l]);
        // pressure: the ghost takes the state of its own fluid neighbour m (press.next)
        // with the density set to 2 rho_w - rho(m) and the normal velocity extrapolated
        // from m and the next cell m2 along the same axis; pressure_abb: from the cell x.
        const bool abb = bc.kind == BoundaryKind::pressure_abb;
        const Index m = abb ? press.cell[l] : press.next[l];
        double cell[Q];
        for (int q = 0; q < Q; ++q) cell[q] = f[q][m];
        double Fx, Fy, Fz, rho, ux, uy, uz;
        force.at(m, Fx, Fy, Fz);
        // Post-collision populations carry momentum rho u + F/2: subtract F for u.
        moments(cell, -Fx, -Fy, -Fz, rho, ux, uy, uz);
        const double cu = cx[i] * ux + cy[i] * uy + cz[i] * uz;
        const double usq = ux * ux + uy * uy + uz * uz;
        if (abb) {
          f[i][press.cell[l] - off[i]] =
              -cell[opposite(i)] + 2.0 * bc.rho * w[i] * (1.0 + 4.5 * cu * cu - 1.5 * usq);
          return;
        }
        double vx = ux, vy = uy, vz = uz;  // ghost velocity
        if (const Index m2 = press.next2[l]; m2 >= 0 && bc.extrapolate_velocity) {
          double c2[Q], r2, ux2, uy2, uz2;
          for (int q = 0; q < Q; ++q) c2[q] = f[q][m2];
          force.at(m2, Fx, Fy, Fz);
          moments(c2, -Fx, -Fy, -Fz, r2, ux2, uy2, uz2);
          // Only the component along the step e = m2 - m (the normal strain of a
          // diverging flow); tangential components keep a zero gradient.
          const Index e = m2 - m;
          if (e == 1 || e == -1) vx = 2.0 * ux - ux2;
          else if (e == px || e == -px) vy = 2.0 * uy - uy2;
          else vz = 2.0 * uz - uz2;
        }
        // Non-equilibrium of m, regularized: only its second-order Hermite part
        // 9/2 w_i (c_i c_i - I/3) : Pi^neq is carried over (ghost modes are not fed back
        // through the boundary, which keeps it stable at small tau).
        double feq[Q];
        equilibrium(rho, ux, uy, uz, feq);
        double p[3][3] = {};
        for (int q = 0; q < Q; ++q) {
          const double g = cell[q] - feq[q];
          const int c3[3] = {cx[q], cy[q], cz[q]};
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) p[a][b] += c3[a] * c3[b] * g;
        }
        const int ci[3] = {cx[i], cy[i], cz[i]};
        double qp = -(p[0][0] + p[1][1] + p[2][2]) / 3.0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) qp += ci[a] * ci[b] * p[a][b];
        const double rho_s = 2.0 * bc.rho - rho;
        const double cv = cx[i] * vx + cy[i] * vy + cz[i] * vz;
        const double vsq = vx * vx + vy * vy + vz * vz;
        const double feq_s = w[i] * rho_s * (1.0 + 3.0 * cv + 4.5 * cv * cv - 1.5 * vsq);
        f[i][press.cell[l] - off[i]] = feq_s + 4.5 * w[i] * qp;
      },
      256);
}

// Pull-stream, moments, collide for one cell n; post-collision populations in c.f.
template <class Op, class Force>
[[gnu::always_inline]] inline void update_cell(const double* const* s, const Index* o, Index n, const Op& op,
                        const Force& force, Cell& c) {
  static_for<Q>([&](auto I) { c.f[I] = s[I][n - o[I]]; });
  force.at(n, c.Fx, c.Fy, c.Fz);
  moments(c.f, c.Fx, c.Fy, c.Fz, c.rho, c.ux, c.uy, c.uz);
  c.n = n;
  op.template collide<Force::active>(c);
}

// Store policy of the kernel. Ordinary stores make the CPU read each destination line
// before overwriting it (write-allocate: 456 B per cell update instead of 304 B).
// StreamingStores computes 8 cells into a local block and writes it with non-temporal
// stores on aligned 64-byte lines, which skip the write-allocate.
struct OrdinaryStores {};
struct StreamingStores {};

// Pull-stream, moments, collide, store, over [begin, end) of one run.
template <class Op, class Force>
inline void stream_collide_run(const double* const* src, double* const* dst, const Index* off,
                               Index begin, Index end, const Op& op, const Force& force,
                               OrdinaryStores = {}) {
  const double* s[Q];
  double* d[Q];
  Index o[Q];
  for (int i = 0; i < Q; ++i) {
    s[i] = src[i];
    d[i] = dst[i];
    o[i] = off[i];
  }
#pragma GCC ivdep
  for (Index n = begin; n < end; ++n) {
    Cell c;
    update_cell(s, o, n, op, force, c);
    static_for<Q>([&](auto I) { d[I][n] = c.f[I]; });
  }
}

#if defined(__AVX512F__)
template <class Op, class Force>
inline void stream_collide_run(const double* const* src, double* const* dst, const Index* off,
                               Index begin, Index end, const Op& op, const Force& force,
                               StreamingStores) {
  const double* s[Q];
  double* d[Q];
  Index o[Q];
  for (int i = 0; i < Q; ++i) {
    s[i] = src[i];
    d[i] = dst[i];
    o[i] = off[i];
  }
  // Head up to the first 64-byte line of dst (all dst arrays share the alignment).
  Index n = begin;
  const auto misalign = [&](Index m) { return (reinterpret_cast<std::uintptr_t>(d[0] + m) & 63u); };
  for (; n < end && misalign(n) != 0; ++n) {
    Cell c;
    update_cell(s, o, n, op, force, c);
    static_for<Q>([&](auto I) { d[I][n] = c.f[I]; });
  }
  for (; n + 8 <= end; n += 8) {
    alignas(64) double out[Q][8];
#pragma GCC ivdep
    for (int l = 0; l < 8; ++l) {
      Cell c;
      update_cell(s, o, n + l, op, force, c);
      static_for<Q>([&](auto I) { out[I][l] = c.f[I]; });
    }
    static_for<Q>([&](auto I) { _mm512_stream_pd(d[I] + n, _mm512_load_pd(out[I])); });
  }
  for (; n < end; ++n) {
    Cell c;
    update_cell(s, o, n, op, force, c);
    static_for<Q>([&](auto I) { d[I][n] = c.f[I]; });
  }
  _mm_sfence();
}
#endif

template <class Op, class Force, class Stores = OrdinaryStores>
void stream_collide(Lattice& lat, const Op& op, const Force& force, Stores stores = {}) {
  const double* src[Q];
  double* dst[Q];
  Index off[Q];
  for (int i = 0; i < Q; ++i) {
    src[i] = lat.f(i);
    dst[i] = lat.f_next(i);
    off[i] = lat.offset(i);
  }
  const std::vector<Run>& runs = lat.runs();
  const std::size_t grain =
      std::max<std::size_t>(1, 8192 / std::size_t(std::max(1, lat.size().nx)));
  parallel_for(
      runs.size(),
      [&](std::size_t r) {
        stream_collide_run(src, dst, off, runs[r].begin, runs[r].end, op, force, stores);
      },
      grain);
}

// A full step: boundaries, stream-collide, swap. Finalizes the lattice if needed.
template <class Op, class Force, class Stores = OrdinaryStores>
void step(Lattice& lat, const Op& op, const Force& force, Stores stores = {}) {
  if (!lat.finalized()) lat.finalize();
  apply_boundaries(lat, force);
  stream_collide(lat, op, force, stores);
  lat.swap();
}

}  // namespace softsand::lbm
