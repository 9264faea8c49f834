// The cemented bonds of a sample (dem/bonds.hpp): a bonded pair pulled apart counts one
// broken bond, a pack at zero strain none, grains cut away take their bonds out of the
// count, and the bond set survives a checkpoint.
#include "dem/bonds.hpp"
#include "dem/damage_band.hpp"
#include "core/checkpoint.hpp"
#include "dem_test_util.hpp"

#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <unistd.h>

using namespace softsand;
using namespace softsand::dem;

namespace {

// Two cemented grains (Ch = 2e5 Pa) of radius 1 mm touching with a 1 um overlap.
DemSystem bonded_pair(const Vec3& v_apart) {
  DemSettings st;
  st.dt = 1e-7;
  DemSystem s(test::box_domain(0.01), test::paper_material(0.5, 0.5, 2e5), st);
  s.add_particle(-1, 0, Vec3(-0.0009995, 0, 0), 0.001, -v_apart);
  s.add_particle(-1, 0, Vec3(0.0009995, 0, 0), 0.001, v_apart);
  s.setup();
  return s;
}

// A cemented simple cubic block of n^3 grains of radius 1 mm, each touching its 6 neighbours
// with a 1 um overlap, at rest: 3 n^2 (n - 1) bonds.
DemSystem cubic_block(int n) {
  DemSettings st;
  st.dt = 1e-7;
  DemSystem s(test::box_domain(0.02), test::paper_material(0.5, 0.5, 2e5), st);
  const double a = 0.002 - 1e-6;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) s.add_particle(-1, 0, Vec3(i * a, j * a, k * a), 0.001);
  s.setup();
  return s;
}

}  // namespace

TEST_CASE("bonds: a bonded pair pulled apart counts one broken bond, and its two grains are damaged") {
  DemSystem s = bonded_pair(Vec3(1.0, 0, 0));
  const BondSet b = record_bonds(s);
  REQUIRE(b.size() == 1);
  CHECK(b.pairs[0] == std::pair<Index, Index>{0, 1});
  BondDamage d = bond_damage(s, b);
  CHECK(d.initial == 1);
  CHECK(d.broken == 0);  // still touching
  // 1 m/s apart against the cohesion: separated well within 200 steps of 0.1 us.
  s.run(200);
  REQUIRE((s.particles().x[1] - s.particles().x[0]).norm() > 0.002);
  d = bond_damage(s, b);
  CHECK(d.initial == 1);
  CHECK(d.broken == 1);
  CHECK(d.fraction() == 1.0);
  CHECK(d.damage_per_grain() == std::vector<double>{1.0, 1.0});
}

TEST_CASE("bonds: a cemented pack at zero strain has no broken bond, and grains cut away leave the count") {
  DemSystem s = cubic_block(4);
  s.run(100);  // cohesion against the small overlap: the block holds together
  const BondSet b = record_bonds(s);
  REQUIRE(b.size() == 3 * 16 * 3);
  const BondDamage d = bond_damage(s, b);
  CHECK(d.initial == static_cast<Index>(b.size()));
  CHECK(d.broken == 0);
  Index per_grain_sum = 0;
  for (int c : d.bonds_per_grain) per_grain_sum += c;
  CHECK(per_grain_sum == 2 * d.initial);
  // Cut away the lower half: only bonds between two remaining grains are counted.
  const std::vector<Index> gone = s.delete_particles(Region::box(Vec3(-1, -1, -1), Vec3(1, 1, 0.003)), true);
  REQUIRE(!gone.empty());
  Index kept = 0;
  for (const auto& [x, y] : b.pairs)
    kept += std::find(gone.begin(), gone.end(), x) == gone.end() && std::find(gone.begin(), gone.end(), y) == gone.end();
  s.setup();
  const BondDamage cut = bond_damage(s, b);
  CHECK(cut.initial == kept);
  CHECK(cut.initial < d.initial);
}

TEST_CASE("bonds: the bond set round-trips through a checkpoint, and a damaged one is refused") {
  DemSystem s = test::walled_scene(120);
  s.run(2000);
  const BondSet b = record_bonds(s);
  REQUIRE(b.size() > 0);
  const std::filesystem::path f =
      std::filesystem::temp_directory_path() / ("softsand_bonds_" + std::to_string(::getpid()) + ".h5");
  Checkpoint ck;
  put_bonds(ck, "ucs/", b);
  ck.save(f);
  const BondSet back = get_bonds(Checkpoint::load(f), "ucs/");
  CHECK(back.pairs == b.pairs);
  Checkpoint odd;
  odd.put("ucs/bonds", std::vector<std::int64_t>{1, 2, 3});
  CHECK_THROWS_AS(get_bonds(odd, "ucs/"), InputError);
  std::filesystem::remove(f);
}

namespace {
// Grain centres filling a cylinder of radius 11 mm and height 40 mm (ucs_small's core).
std::vector<Vec3> cylinder_cloud(std::size_t n) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> x;
  while (x.size() < n) {
    const Vec3 p(11e-3 * u(rng), 11e-3 * u(rng), 20e-3 + 20e-3 * u(rng));
    if (std::hypot(p.x(), p.y()) <= 11e-3) x.push_back(p);
  }
  return x;
}
}  // namespace

TEST_CASE("damage band: a tilted slab, a vertical split and diffuse damage are told apart") {
  const std::vector<Vec3> x = cylinder_cloud(6000);
  const Vec3 axis = Vec3::UnitZ(), centre(0, 0, 20e-3);
  auto slab = [&](double inclination_deg, double width) {
    const double a = inclination_deg * std::numbers::pi / 180;
    const Vec3 n(std::sin(a), 0, std::cos(a));  // the plane's normal, at `a` from the axis
    std::vector<double> d(x.size(), 0.1);       // light damage everywhere, below the threshold
    for (std::size_t i = 0; i < x.size(); ++i)
      if (std::fabs(n.dot(x[i] - centre)) < 0.5 * width) d[i] = 0.8;
    return d;
  };
  const DamageBand shear = damage_band(x, slab(60, 4e-3), axis, 0.5);
  CHECK(shear.inclination_deg == doctest::Approx(60).epsilon(0.05));
  CHECK(shear.planarity > 0.6);
  CHECK(shear.thickness_m == doctest::Approx(4e-3).epsilon(0.15));
  const DamageBand split = damage_band(x, slab(90, 4e-3), axis, 0.5);
  CHECK(split.inclination_deg == doctest::Approx(90).epsilon(0.05));
  CHECK(split.planarity > 0.6);
  const DamageBand flat = damage_band(x, slab(0, 4e-3), axis, 0.5);
  CHECK(flat.inclination_deg < 4);
  // Damage spread like the sample (every grain, or a random half) has no thin direction.
  const DamageBand everywhere = damage_band(x, std::vector<double>(x.size(), 0.6), axis, 0.5);
  CHECK(everywhere.damaged_grains == static_cast<Index>(x.size()));
  CHECK(everywhere.planarity < 0.05);
  std::vector<double> half(x.size(), 0.0);
  for (std::size_t i = 0; i < x.size(); i += 2) half[i] = 1.0;
  CHECK(damage_band(x, half, axis, 0.5).planarity < 0.15);
  // Too few damaged grains: nothing is claimed.
  std::vector<double> three(x.size(), 0.0);
  three[0] = three[1] = three[2] = 1.0;
  const DamageBand none = damage_band(x, three, axis, 0.5);
  CHECK(none.damaged_grains == 3);
  CHECK(none.planarity == 0);
}

TEST_SUITE_END();
