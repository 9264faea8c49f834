// The PSM decorator on single-precision storage (fluid.precision: single): the same bits on
// 1 and 2 threads, a restart bit for bit, forces within round-off of double, and a
// checkpoint of one precision refused by a system of the other.
#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <tbb/global_control.h>

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "coupling_test_util.hpp"

using namespace softsand;
using namespace softsand::coupling;
using namespace softsand::coupling::test;

namespace {

CouplingOptions with_precision(lbm::Precision p) {
  CouplingOptions o;
  o.precision = p;
  return o;
}

// Moving and spinning grains 0.1 cells apart: single-entry cells (the dense kernel) and
// cells of two grains (the exact per-entry code).
const std::vector<Sphere> grains = {{Vec3(5.2, 6.0, 8.0), 2.6, Vec3(0.02, 0, 0), Vec3(0, 0, 50)},
                                    {Vec3(10.3, 6.0, 8.1), 2.4, Vec3(-0.01, 0.01, 0)}};

}  // namespace

TEST_CASE("PSM in single precision: the same bits on 1 and 2 threads") {
  auto run = [](int threads) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    CoupledSystem sys = make_cube(20, grains, with_precision(lbm::Precision::single_precision));
    sys.run(20);
    return std::make_pair(sys.hydro_force(), sys.lattice().save_populations());
  };
  const auto a = run(1), b = run(2);
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);
}

TEST_CASE("PSM in single precision: forces within 1e-5 of double") {
  CoupledSystem d = make_cube(20, grains, with_precision(lbm::Precision::double_precision));
  CoupledSystem s = make_cube(20, grains, with_precision(lbm::Precision::single_precision));
  d.run(30);
  s.run(30);
  double fmax = 0, df = 0;
  for (std::size_t g = 0; g < grains.size(); ++g) {
    fmax = std::max(fmax, d.hydro_force()[g].norm());
    df = std::max(df, (d.hydro_force()[g] - s.hydro_force()[g]).norm());
  }
  std::printf("PSM single vs double: |F| max %.3e N, |dF| max %.3e N (%.2e relative)\n", fmax, df, df / fmax);
  CHECK(fmax > 0);
  CHECK(df < 1e-5 * fmax);
}

TEST_CASE("PSM in single precision: a checkpoint restart continues bit for bit, the other precision is refused") {
  CoupledSystem a = make_cube(20, grains, with_precision(lbm::Precision::single_precision));
  a.run(12);
  Checkpoint cp;
  a.save(cp);
  const auto path = std::filesystem::temp_directory_path() /
                    ("softsand_psm_single_restart_" + std::to_string(::getpid()) + ".h5");
  cp.save(path);
  a.run(13);

  CoupledSystem b = make_cube(20, grains, with_precision(lbm::Precision::single_precision));
  const Checkpoint back = Checkpoint::load(path);
  b.restore(back);
  b.run(13);
  CHECK(a.steps_done() == b.steps_done());
  CHECK(a.lattice().save_populations() == b.lattice().save_populations());
  CHECK(a.hydro_force() == b.hydro_force());

  CoupledSystem other = make_cube(20, grains, with_precision(lbm::Precision::double_precision));
  CHECK_THROWS_WITH_AS(other.restore(back), doctest::Contains("single precision"), InputError);
  Checkpoint from_double;
  other.save(from_double);
  CoupledSystem c = make_cube(20, grains, with_precision(lbm::Precision::single_precision));
  CHECK_THROWS_WITH_AS(c.restore(from_double), doctest::Contains("stored in double precision, but this lattice stores single"), InputError);
  std::filesystem::remove(path);
}
