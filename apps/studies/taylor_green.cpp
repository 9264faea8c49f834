#include "apps/studies/taylor_green.hpp"

#include "lbm/fields.hpp"
#include "lbm/solver.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace softsand::lbm {

double kinetic_energy(const Lattice& lat) {
  const auto m = lattice_moments(lat, {0, 0, 0});
  double e = 0;
  for (std::size_t c = 0; c < m.ux.size(); ++c)
    e += m.rho[c] * (m.ux[c] * m.ux[c] + m.uy[c] * m.uy[c] + m.uz[c] * m.uz[c]);
  return 0.5 * e;
}

TaylorGreenDecay measure_taylor_green_decay(const CollisionParams& p, int n, double u0, Precision precision) {
  Lattice lat({n, n, 1}, {0, precision});
  const double k = 2.0 * std::numbers::pi / n;
  lat.set_equilibrium(
      [&](int i, int j, int) {
        const double x = k * (i + 0.5), y = k * (j + 0.5);
        return 1.0 - 3.0 * u0 * u0 / 4.0 * (std::cos(2 * x) + std::cos(2 * y));
      },
      [&](int i, int j, int) {
        const double x = k * (i + 0.5), y = k * (j + 0.5);
        return std::array<double, 3>{-u0 * std::cos(x) * std::sin(y), u0 * std::sin(x) * std::cos(y), 0.0};
      });
  Solver s(lat, p);
  const double nu = (p.tau - 0.5) / 3.0;
  const int t0 = 10, T = static_cast<int>(std::lround(1.0 / (4.0 * nu * k * k)));  // one e-folding
  s.run(t0);
  const double e0 = kinetic_energy(lat);
  s.run(T);
  const double e1 = kinetic_energy(lat);
  return {std::log(e0 / e1) / (4.0 * k * k * T), static_cast<long>(t0 + T)};
}

}  // namespace softsand::lbm
