#pragma once
// One lattice-Boltzmann time step, in place (the AA pattern, lattice.hpp): the boundary
// pass over the link lists, then the fused stream-collide kernel over the runs of fluid
// cells, then Lattice::advance (the parity flips).
//
//   apply_boundaries(lat, force)    reads post(q, .) at fluid cells, writes post(i, s) at
//                                   the non-fluid end s of each boundary link (and the
//                                   periodic ghost copies); its cost is proportional to
//                                   the links (pressure links share one state per
//                                   boundary cell, PressureSources)
//   stream_collide(lat, op, force)  reads f_q(x) = post(q, x - c_q) for fluid x (or
//                                   post(-q, x) for the run's bounced directions: resting
//                                   walls need no link), writes f*_q(x) to the slots of
//                                   the next parity
//
// Every write goes to a slot owned by one loop index, so the result is bitwise the same
// for any thread count and for either parity. Op is a collision policy (collision.hpp),
// Force a forcing policy (cell.hpp). The inner loop over a run is free of branches and
// vectorises (SoA, unit stride for every direction).
#include <algorithm>
#include <array>
#include <cstdint>

#include "core/parallel.hpp"
#include "lbm/cell.hpp"
#include "lbm/lattice.hpp"

namespace softsand::lbm {

// Density and Guo velocity of the post-collision populations of cell n (which carry the
// momentum rho u + F/2: F is subtracted).
template <class Force, class View>
[[gnu::always_inline]] inline void post_moments(const View& post, Index n, const Force& force, double (&cell)[Q],
                                                double& rho, double& ux, double& uy, double& uz) {
  for (int q = 0; q < Q; ++q) cell[q] = post(q, n);
  double Fx, Fy, Fz;
  force.at(n, Fx, Fy, Fz);
  moments(cell, -Fx, -Fy, -Fz, rho, ux, uy, uz);
}

// The boundary cells of x faces lie one per row: every slot a link touches is a cache
// (and, without huge pages, TLB) miss, and the loop bodies are long enough that the CPU
// does not run far ahead on its own. The passes prefetch the slots of the link (or
// source) `ahead` iterations on (perf: 83% of the pressure-link time sat on one load).
inline constexpr std::size_t boundary_prefetch_ahead = 8;

template <class S, class Force>
void apply_boundaries_as(Lattice& lat, const Force& force) {
  using Codec = PopulationCodec<S>;
  lat.fill_periodic_ghosts();
  const SlotsOf<S> post = lat.post_collision<S>();
  Index off[Q];
  for (int i = 0; i < Q; ++i) off[i] = lat.offset(i);
  LinkList& walls = lat.wall_links();
  const bool record = !walls.in.empty();  // only with moving walls (lattice.hpp)
  parallel_for(
      walls.size(),
      [&](std::size_t l) {
        if (const std::size_t p = l + boundary_prefetch_ahead; p < walls.size()) {
          const int ip = walls.dir[p];
          __builtin_prefetch(&post.slot(opposite(ip), walls.cell[p]));
          __builtin_prefetch(&post.slot(ip, walls.cell[p] - off[ip]), 1);
        }
        const Index n = walls.cell[l];
        const int i = walls.dir[l];
        const BoundaryCondition& bc = lat.boundary(walls.bc[l]);
        const double lost = post(opposite(i), n);
        double v = lost;
        if (bc.kind == BoundaryKind::moving_wall) {
          double rho = 0;
          for (int q = 0; q < Q; ++q) rho += post(q, n);
          const double cu = cx[i] * bc.u[0] + cy[i] * bc.u[1] + cz[i] * bc.u[2];
          v += 6.0 * w[i] * rho * cu;
        }
        // The flux records what was stored (in single: after rounding), so that the
        // mass balance closes on the populations the fluid actually receives.
        const S stored = Codec::encode(v, i);
        if (record) {
          walls.in[l] = Codec::decode(stored, i);
          walls.out[l] = lost;
        }
        post.slot(i, n - off[i]) = stored;
      },
      1024);
  // pressure: the ghost takes the state of its own fluid neighbour m (a source row) with
  // the density set to 2 rho_w - rho(m) and the normal velocity extrapolated from m and
  // the next cell m2 along the same axis. First the sources (one per boundary cell), then
  // the links.
  PressureSources& src = lat.pressure_sources();
  const Index px = lat.px();
  parallel_for(
      src.size(),
      [&](std::size_t r) {
        if (const std::size_t p = r + 2; p < src.size()) {
          for (int q = 0; q < Q; ++q) __builtin_prefetch(&post.slot(q, src.m[p]));
          if (src.m2[p] >= 0 && src.extrapolate[p])
            for (int q = 0; q < Q; ++q) __builtin_prefetch(&post.slot(q, src.m2[p]));
        }
        const Index m = src.m[r];
        double cell[Q], rho, ux, uy, uz;
        post_moments(post, m, force, cell, rho, ux, uy, uz);
        double vx = ux, vy = uy, vz = uz;  // ghost velocity
        if (const Index m2 = src.m2[r]; m2 >= 0 && src.extrapolate[r]) {
          double c2[Q], r2, ux2, uy2, uz2;
          post_moments(post, m2, force, c2, r2, ux2, uy2, uz2);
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
        double* st = src.state.data() + r * PressureSources::width;
        const double row[PressureSources::width] = {rho,     ux,      uy,      uz,      vx,      vy,     vz,
                                                    p[0][0], p[1][1], p[2][2], p[0][1], p[0][2], p[1][2]};
        std::copy(row, row + PressureSources::width, st);
      },
      64);
  LinkList& press = lat.pressure_links();
  parallel_for(
      press.size(),
      [&](std::size_t l) {
        if (const std::size_t p = l + boundary_prefetch_ahead; p < press.size()) {
          const int ip = press.dir[p];
          __builtin_prefetch(&post.slot(opposite(ip), press.cell[p]));
          __builtin_prefetch(&post.slot(ip, press.cell[p] - off[ip]), 1);
        }
        const int i = press.dir[l];
        const Index x = press.cell[l];
        const BoundaryCondition& bc = lat.boundary(press.bc[l]);
        const double lost = post(opposite(i), x);
        double v;
        if (bc.kind == BoundaryKind::pressure_abb) {  // from the cell x itself
          double cell[Q], rho, ux, uy, uz;
          post_moments(post, x, force, cell, rho, ux, uy, uz);
          const double cu = cx[i] * ux + cy[i] * uy + cz[i] * uz;
          const double usq = ux * ux + uy * uy + uz * uz;
          v = -cell[opposite(i)] + 2.0 * bc.rho * w[i] * (1.0 + 4.5 * cu * cu - 1.5 * usq);
        } else {
          const double* st = src.state.data() + std::size_t(press.source[l]) * PressureSources::width;
          const double rho = st[0];
          const double* u = bc.extrapolate_velocity ? st + 4 : st + 1;
          const double vx = u[0], vy = u[1], vz = u[2];
          // p[a][b] is symmetric bit for bit (the same sums in the same order).
          const double p[3][3] = {{st[7], st[10], st[11]}, {st[10], st[8], st[12]}, {st[11], st[12], st[9]}};
          const int ci[3] = {cx[i], cy[i], cz[i]};
          double qp = -(p[0][0] + p[1][1] + p[2][2]) / 3.0;
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) qp += ci[a] * ci[b] * p[a][b];
          const double rho_s = 2.0 * bc.rho - rho;
          const double cv = cx[i] * vx + cy[i] * vy + cz[i] * vz;
          const double vsq = vx * vx + vy * vy + vz * vz;
          const double feq_s = w[i] * rho_s * (1.0 + 3.0 * cv + 4.5 * cv * cv - 1.5 * vsq);
          v = feq_s + 4.5 * w[i] * qp;
        }
        const S stored = Codec::encode(v, i);
        press.in[l] = Codec::decode(stored, i);
        press.out[l] = lost;
        post.slot(i, x - off[i]) = stored;
      },
      1024);
}

template <class Force>
void apply_boundaries(Lattice& lat, const Force& force) {
  lat.with_storage([&](auto tag) { apply_boundaries_as<typename decltype(tag)::type>(lat, force); });
}

// The raw slots of one step: f_q(n) = in[q][n] and f*_q(n) goes to out[q][n] (both
// views of the lattice's single array set, the shift folded into the pointer: 38
// pointers, not 38 pointers and 38 shifts, compete for the registers of the kernel
// loop). A shifted pointer stays inside the allocation: the shift is below one array's
// stride and direction 0, the first array, is never shifted.
// S: the stored type (double or float); the loads decode, the stores encode
// (PopulationCodec: in single the deviation from w_q, one add per population).
template <class S>
struct StepSlots {
  using Codec = PopulationCodec<S>;
  const S* in[Q];
  S* out[Q];
  // f*_{-q}(n) = bounce[q][n], the cell's own post-collision slot of the opposite direction:
  // what a resting no-slip link would return (Run::bounce).
  const S* bounce[Q];
  explicit StepSlots(Lattice& lat) {
    const ConstSlotsOf<S> i = lat.step_input<S>();
    const SlotsOf<S> o = lat.step_output<S>();
    const ConstSlotsOf<S> p = lat.post_collision<S>();
    for (std::size_t q = 0; q < std::size_t(Q); ++q) {
      in[q] = i.base[q] + i.shift[q];
      out[q] = o.base[q] + o.shift[q];
      const std::size_t o_q = std::size_t(opposite(int(q)));
      bounce[q] = p.base[o_q] + p.shift[o_q];
    }
  }
  // The slots of one run: its bounced directions read the cell's own opposite slot.
  StepSlots for_run(const Run& run) const {
    StepSlots k = *this;
    for (std::size_t q = 1; q < std::size_t(Q); ++q)
      if (run.bounce >> q & 1u) k.in[q] = bounce[q];
    return k;
  }
};

// Moments and collision of cell n whose streamed populations are in c.f.
template <class Op, class Force>
[[gnu::always_inline]] inline void collide_cell(Index n, const Op& op, const Force& force, Cell& c) {
  force.at(n, c.Fx, c.Fy, c.Fz);
  moments(c.f, c.Fx, c.Fy, c.Fz, c.rho, c.ux, c.uy, c.uz);
  c.n = n;
  op.template collide<Force::active>(c);
}

// Stream (load f_q(n)), moments, collide for one cell n; post-collision populations in c.f.
template <class S, class Op, class Force>
[[gnu::always_inline]] inline void update_cell(const StepSlots<S>& k, Index n, const Op& op, const Force& force,
                                               Cell& c) {
  static_for<Q>([&](auto I) { c.f[I] = StepSlots<S>::Codec::decode(k.in[I][n], I); });
  collide_cell(n, op, force, c);
}

template <class S>
[[gnu::always_inline]] inline void store_cell(const StepSlots<S>& k, Index n, const double (&f)[Q]) {
  static_for<Q>([&](auto I) { k.out[I][n] = StepSlots<S>::Codec::encode(f[I], I); });
}

// Stream, moments, collide, store, over [begin, end) of one run. In place: the cells of
// a run touch disjoint slots (lattice.hpp), hence ivdep.
template <class S, class Op, class Force>
inline void stream_collide_run(const StepSlots<S>& slots, Index begin, Index end, const Op& op, const Force& force) {
  const StepSlots<S> k = slots;  // a local copy: the pointers stay in registers
#pragma GCC ivdep
  for (Index n = begin; n < end; ++n) {
    Cell c;
    update_cell(k, n, op, force, c);
    store_cell(k, n, c.f);
  }
}

template <class S, class Op, class Force>
void stream_collide_as(Lattice& lat, const Op& op, const Force& force) {
  const StepSlots<S> slots(lat);
  const std::vector<Run>& runs = lat.runs();
  const std::size_t grain =
      std::max<std::size_t>(1, 8192 / std::size_t(std::max(1, lat.size().nx)));
  parallel_for(
      runs.size(),
      [&](std::size_t r) { stream_collide_run(slots.for_run(runs[r]), runs[r].begin, runs[r].end, op, force); },
      grain);
}

template <class Op, class Force>
void stream_collide(Lattice& lat, const Op& op, const Force& force) {
  lat.with_storage([&](auto tag) { stream_collide_as<typename decltype(tag)::type>(lat, op, force); });
}

// A full step: boundaries, stream-collide, advance. Finalizes the lattice if needed.
template <class Op, class Force>
void step(Lattice& lat, const Op& op, const Force& force) {
  if (!lat.finalized()) lat.finalize();
  apply_boundaries(lat, force);
  stream_collide(lat, op, force);
  lat.advance();
}

}  // namespace softsand::lbm
