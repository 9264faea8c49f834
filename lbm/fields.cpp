#include "lbm/fields.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "lbm/cell.hpp"

namespace softsand::lbm {

LatticeMoments lattice_moments(const Lattice& lat, std::array<double, 3> F) {
  const LatticeSize s = lat.size();
  const std::size_t cells = std::size_t(s.cells());
  LatticeMoments m;
  m.rho.resize(cells);
  m.ux.resize(cells);
  m.uy.resize(cells);
  m.uz.resize(cells);
  lat.with_storage([&](auto tag) {
    const ConstSlotsOf<typename decltype(tag)::type> post = lat.post_collision<typename decltype(tag)::type>();
    parallel_for(std::size_t(s.ny) * s.nz, [&](std::size_t row) {
      const int j = int(row % std::size_t(s.ny)), k = int(row / std::size_t(s.ny));
      for (int i = 0; i < s.nx; ++i) {
        const Index n = lat.index(i, j, k);
        const std::size_t out = std::size_t(i) + std::size_t(s.nx) * row;
        const Flag fl = lat.flag_at(n);
        if (fl != fluid_flag) {
          const BoundaryCondition& bc = lat.boundary(fl);
          m.rho[out] = (bc.kind == BoundaryKind::pressure || bc.kind == BoundaryKind::pressure_abb)
                           ? bc.rho
                           : 1.0;
          const bool moving = bc.kind == BoundaryKind::moving_wall;
          m.ux[out] = moving ? bc.u[0] : 0.0;
          m.uy[out] = moving ? bc.u[1] : 0.0;
          m.uz[out] = moving ? bc.u[2] : 0.0;
          continue;
        }
        double c[Q];
        for (int q = 0; q < Q; ++q) c[q] = post(q, n);
        moments(c, -F[0], -F[1], -F[2], m.rho[out], m.ux[out], m.uy[out], m.uz[out]);
      }
    }, 16);
  });
  return m;
}

FluidFields fluid_fields(const Lattice& lat, const LbmUnits& units, std::array<double, 3> F) {
  const LatticeMoments m = lattice_moments(lat, F);
  const LatticeSize s = lat.size();
  const std::size_t cells = std::size_t(s.cells());
  FluidFields out;
  out.nx = s.nx;
  out.ny = s.ny;
  out.nz = s.nz;
  out.pressure.resize(cells);
  out.velocity.resize(3 * cells);
  out.density.resize(cells);
  out.flag.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    if (!std::isfinite(m.rho[c]) || !std::isfinite(m.ux[c]) || !std::isfinite(m.uy[c]) ||
        !std::isfinite(m.uz[c])) {
      const int i = int(c % std::size_t(s.nx)), j = int((c / std::size_t(s.nx)) % std::size_t(s.ny)),
                k = int(c / (std::size_t(s.nx) * std::size_t(s.ny)));
      throw InstabilityError("LBM field output refused: non-finite density or velocity at cell (" +
                             std::to_string(i) + ", " + std::to_string(j) + ", " +
                             std::to_string(k) + "); the run became unstable (see the stability"
                             " report; check the watchdog interval)");
    }
    out.pressure[c] = units.density_to_pressure(m.rho[c]);
    out.density[c] = units.density_to_si(m.rho[c]);
    out.velocity[3 * c] = units.velocity_to_si(m.ux[c]);
    out.velocity[3 * c + 1] = units.velocity_to_si(m.uy[c]);
    out.velocity[3 * c + 2] = units.velocity_to_si(m.uz[c]);
  }
  for (int k = 0; k < s.nz; ++k)
    for (int j = 0; j < s.ny; ++j)
      for (int i = 0; i < s.nx; ++i)
        out.flag[std::size_t(i) + std::size_t(s.nx) * (std::size_t(j) + std::size_t(s.ny) * k)] =
            lat.flag(i, j, k);
  return out;
}

}  // namespace softsand::lbm
