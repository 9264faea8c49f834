// Bad input is refused with a reason: tau <= 1/2, a pressure boundary on no cells, a
// lattice too big for memory (before allocation, with the bytes needed); the stability
// report on the paper's fluid.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "lbm/solver.hpp"
#include "lbm/stability.hpp"

using namespace softsand;
using namespace softsand::lbm;

TEST_CASE("tau <= 1/2 is refused") {
  Lattice lat({4, 4, 4});
  for (double tau : {0.5, 0.3, -1.0}) {
    CHECK_THROWS_AS(Solver(lat, {CollisionKind::bgk, tau}), InputError);
    CHECK_THROWS_AS(Solver(lat, {CollisionKind::regularized, tau}), InputError);
    CHECK_THROWS_AS(LbmUnits::from_tau(1e-4, tau, 1e-6, 1000), InputError);
  }
  CHECK_THROWS_AS(Solver(lat, {CollisionKind::trt, 0.8, 0.0}), InputError);
  try {
    Solver s(lat, {CollisionKind::trt, 0.5});
    FAIL("accepted tau = 0.5");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("tau = 0.5") != std::string::npos);
  }
}

TEST_CASE("a pressure boundary on no cells is refused") {
  {  // a region that holds no cell
    Lattice lat({8, 8, 8});
    const Flag in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.01});
    lat.mark(in, [](int i, int, int) { return i > 100; });
    try {
      lat.finalize();
      FAIL("accepted an empty inlet");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("'inlet'") != std::string::npos);
    }
  }
  {  // cells that touch no fluid: buried inside a solid block
    Lattice lat({8, 8, 8});
    lat.mark(solid_flag, [](int i, int j, int k) { return i < 4 && j < 4 && k < 4; });
    const Flag in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.01});
    lat.set_flag(1, 1, 1, in);
    CHECK_THROWS_AS(lat.finalize(), InputError);
  }
  {  // on a face, the same boundary is fine
    Lattice lat({8, 8, 8});
    const Flag in = lat.add_boundary({"inlet", BoundaryKind::pressure, 1.01});
    lat.set_face(Face::x_min, in);
    CHECK_NOTHROW(lat.finalize());
    CHECK(lat.pressure_links().size() == 8 * 8 * 5);
  }
  {
    Lattice lat({4, 4, 4});
    CHECK_THROWS_AS(lat.add_boundary({"bad", BoundaryKind::pressure, -1.0}), InputError);
  }
}

TEST_CASE("a lattice too big for memory is refused before allocation, with the bytes") {
  const LatticeSize huge{20000, 20000, 20000};
  const std::size_t need = memory_estimate(huge);
  CHECK(need > std::size_t(19) * 8 * 20000ull * 20000ull * 20000ull);  // one population set (in place)
  try {
    Lattice lat(huge);
    FAIL("accepted a 20000^3 lattice");
  } catch (const InputError& e) {
    const std::string m = e.what();
    CHECK(m.find(std::to_string(need) + " bytes") != std::string::npos);
    CHECK(m.find("needs") != std::string::npos);
  }
  // An explicit limit applies the same way.
  const LatticeSize small{64, 64, 64};
  CHECK_THROWS_AS(Lattice(small, {memory_estimate(small) - 1}), InputError);
  CHECK_NOTHROW(Lattice(small, {memory_estimate(small)}));
  CHECK_THROWS_AS(Lattice({0, 4, 4}), InputError);
}

TEST_CASE("stability report: the paper's 0.1 cP fluid") {
  // nu = 1e-7 m^2/s (0.1 cP, 1000 kg/m^3), 6 cells per 1.363 mm grain, 10 kPa injection.
  const double dx = 1.363e-3 / 6, nu = 1e-7, rho = 1000, dp = 1e4;
  {  // dt from tau = 0.5 + 1e-4: tiny dt, low Mach, but cell Re = 1000s -> refused for TRT
    const LbmUnits u = LbmUnits::from_tau(dx, 0.5 + 1e-4, nu, rho);
    const auto r = assess_stability(u, {CollisionKind::trt, dp, 0});
    std::printf("%s", r.text().c_str());
    CHECK(r.tau == doctest::Approx(0.5001));
    CHECK(r.cell_reynolds == doctest::Approx(std::sqrt(2 * dp / rho) * dx / nu));
    CHECK(r.has(Severity::error));
    CHECK_THROWS_AS(enforce(r, StabilityPolicy::refuse), InputError);
    CHECK_NOTHROW(enforce(r, StabilityPolicy::warn));
    const auto g = assess_stability(u, {CollisionKind::regularized, dp, 0});
    CHECK(g.cell_reynolds > 1500);  // Bernoulli bound 4.5 m/s: even regularized refused
    CHECK(g.has(Severity::error));
  }
  {  // a dt too large for the speed: Mach refused, with a dt in the advice
    const LbmUnits u = LbmUnits::from_dt(dx, 1e-4, nu, rho);
    const auto r = assess_stability(u, {CollisionKind::regularized, dp, 0});
    std::printf("%s", r.text().c_str());
    CHECK(r.mach > 0.5);
    CHECK(r.has(Severity::error));
    CHECK(r.text().find("reduce dt to about") != std::string::npos);
  }
  {  // low tau with open boundaries: only regularized + zero-gradient velocity accepted
    const LbmUnits u = LbmUnits::from_tau(1e-4, 0.51, 1e-6, 1000);
    CHECK(assess_stability(u, {CollisionKind::trt, 0.1, 0.01, true, false}).has(Severity::error));
    CHECK(assess_stability(u, {CollisionKind::regularized, 0.1, 0.01, true, true}).has(Severity::error));
    CHECK_FALSE(assess_stability(u, {CollisionKind::regularized, 0.1, 0.01, true, false}).has(Severity::error));
  }
  {  // a gentle case passes
    const LbmUnits u = LbmUnits::from_dt(1e-4, 1e-4, 1e-6, 1000);  // tau = 0.53
    const auto r = assess_stability(u, {CollisionKind::trt, 1.0, 0});
    CHECK_FALSE(r.has(Severity::error));
    CHECK_NOTHROW(enforce(r, StabilityPolicy::refuse));
  }
  {
    const LbmUnits u = LbmUnits::from_dt(1e-4, 1e-6, 1e-6, 1000);
    CHECK(u.tau() == doctest::Approx(0.5 + 3e-4));
    CHECK(u.velocity_to_si(u.velocity_to_lattice(0.3)) == doctest::Approx(0.3));
    CHECK(u.density_to_pressure(u.pressure_to_density(123.0)) == doctest::Approx(123.0));
    CHECK_THROWS_AS(LbmUnits::from_dt(-1, 1e-6, 1e-6, 1000), InputError);
  }
}
