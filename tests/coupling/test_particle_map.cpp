// The particle map's update costs what moved: the tables it keeps by updating only the
// cells of moved grains are those of a full rebuild (bitwise), only moved grains are
// remapped, and a coupled run with a remap distance stays thread- and restart-exact.
#include <doctest/doctest.h>
TEST_SUITE_BEGIN("unit");

#include <algorithm>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <tbb/global_control.h>
#include <unistd.h>

#include "coupling/particle_map.hpp"
#include "coupling_test_util.hpp"

using namespace softsand;
using namespace softsand::coupling;
using namespace softsand::coupling::test;

namespace {

// A 24 x 20 x 16 lattice, periodic in x and y, walls at z, with a solid block (cells that
// take no entries) and 40 overlapping grains of radius 1.5-3 cells.
struct Scene {
  lbm::Lattice lat{{24, 20, 16}};
  dem::ParticleStore p;
  Scene() {
    lat.set_face(lbm::Face::z_min, lbm::solid_flag);
    lat.set_face(lbm::Face::z_max, lbm::solid_flag);
    lat.mark(lbm::solid_flag, [](int i, int j, int k) { return i >= 10 && i < 13 && j < 4 && k < 5; });
    lat.finalize();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> ux(0, 24), uy(0, 20), uz(1, 15), ur(1.5, 3);
    for (int i = 0; i < 40; ++i) p.add(i, 0, Vec3(ux(rng), uy(rng), uz(rng)), ur(rng), 2500);
  }
};

MapOptions options(double remap = 0) {
  MapOptions o;
  o.dx = 1;
  o.remap_distance = remap;
  return o;
}

void random_velocities(dem::ParticleStore& p, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 0.01);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.v[i] = Vec3(g(rng), g(rng), g(rng));
    p.omega[i] = Vec3(g(rng), g(rng), g(rng));
  }
}

// The tables `m` keeps against those of a map built afresh (exact remap) for the scene's
// grains as they are: bitwise, cell by cell. The velocities must have been set on `m`.
void check_same_as_fresh_map(const ParticleMap& m, const Scene& s) {
  ParticleMap full(s.lat, options());
  full.update(s.p, 0.8);
  full.set_solid_velocities(s.p, 1.0);
  REQUIRE(m.entries() == full.entries());
  CHECK(m.shared_entries() == full.shared_entries());
  CHECK(m.cell_solid_fraction() == full.cell_solid_fraction());
  const auto a = m.kernel_view(), b = full.kernel_view();
  REQUIRE(a.size() == b.size());
  int differing = 0;
  for (std::size_t c = 0; c < a.size(); ++c) differing += !(a[c] == b[c]);
  CHECK(differing == 0);
}

}  // namespace

TEST_CASE("particle map - updating the cells of moved grains gives the tables of a full rebuild") {
  Scene s;
  ParticleMap inc(s.lat, options());
  std::mt19937 rng(11);
  CHECK(inc.update(s.p, 0.8) == 40);  // the first update maps everything
  std::uniform_int_distribution<int> pick(0, 39), how_many(1, 4);
  std::normal_distribution<double> small(0, 0.05), large(0, 2.0);
  for (int round = 0; round < 30; ++round) {
    // a few grains move (some by a fraction of a cell, some by cells, across the periodic
    // faces and next to the solid block); the others keep their bits
    const int moving = how_many(rng);
    std::vector<int> chosen;
    for (int m = 0; m < moving; ++m) {
      const int i = pick(rng);
      if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
      chosen.push_back(i);
      Vec3& x = s.p.x[std::size_t(i)];
      const bool far = round % 3 == 0;
      x += Vec3(far ? large(rng) : small(rng), far ? large(rng) : small(rng), small(rng));
      x.x() = std::fmod(x.x() + 24, 24.0);
      x.y() = std::fmod(x.y() + 20, 20.0);
      x.z() = std::clamp(x.z(), 1.0, 15.0);
    }
    CHECK(inc.update(s.p, 0.8) == Index(chosen.size()));
    random_velocities(s.p, rng);
    inc.set_solid_velocities(s.p, 1.0);

    check_same_as_fresh_map(inc, s);
  }
  CHECK(inc.shared_entries() > 0);  // the scene has cells shared by two grains
  CHECK(inc.update(s.p, 0.8) == 0);  // nothing moved: nothing remapped
}

TEST_CASE("particle map - each entry's offset is the one its cover computed, across the periodic edges") {
  // The kernel computes the offsets r (cell centre - grain centre, unwrapped) from the cell,
  // its periodic image and the mapped centre (slot_offset); its u_s = omega x r must use
  // exactly the cover's r. With v = 0 and a unit spin about z, u_s = (-r_y, r_x, 0); about x,
  // u_s = (0, -r_z, r_y): the bits of r.
  Scene s;
  s.p.x[0] = Vec3(0.4, 19.7, 8.0);  // across both periodic edges at once
  s.p.x[1] = Vec3(23.2, 5.0, 3.1);
  GridShape grid;
  grid.n = {24, 20, 16};
  grid.periodic = {true, true, false};
  std::map<std::pair<Index, std::int32_t>, std::array<double, 3>> cover_r;
  int wrapped = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    std::vector<CellCover> cover;
    sphere_cover({s.p.x[i].x(), s.p.x[i].y(), s.p.x[i].z()}, s.p.radius[i], grid, 6, cover);
    for (const CellCover& c : cover) {
      if (s.lat.flag(c.ijk[0], c.ijk[1], c.ijk[2]) != lbm::fluid_flag) continue;
      cover_r[{s.lat.index(c.ijk[0], c.ijk[1], c.ijk[2]), std::int32_t(i)}] = {c.rx, c.ry, c.rz};
      const double ux = c.rx + s.p.x[i].x() - 0.5, uy = c.ry + s.p.x[i].y() - 0.5;
      wrapped += std::abs(ux - c.ijk[0]) > 1 || std::abs(uy - c.ijk[1]) > 1;
    }
  }
  CHECK(wrapped > 20);  // the scene does reach across the edges
  ParticleMap m(s.lat, options());
  m.update(s.p, 0.8);
  std::size_t compared = 0;
  for (const Vec3& spin : {Vec3(0, 0, 1), Vec3(1, 0, 0)}) {
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      s.p.v[i] = Vec3::Zero();
      s.p.omega[i] = spin;
    }
    m.set_solid_velocities(s.p, 1.0);
    for (const ParticleMap::CellView& v : m.kernel_view())
      for (std::size_t e = 0; e < v.particles.size(); ++e) {
        const auto it = cover_r.find({v.cell, v.particles[e]});
        REQUIRE(it != cover_r.end());
        const std::array<double, 3>& r = it->second;
        if (spin.z() == 1) {
          CHECK(v.usx[e] == -r[1]);
          CHECK(v.usy[e] == r[0]);
        } else {
          CHECK(v.usy[e] == -r[2]);
          CHECK(v.usz[e] == r[1]);
        }
        ++compared;
      }
  }
  CHECK(compared == 2 * cover_r.size());
}

TEST_CASE("particle map - the solid fraction by slabs is the whole one's values, across layer edges") {
  Scene s;  // 24 x 20 cells a layer
  ParticleMap m(s.lat, options());
  m.update(s.p, 0.8);
  const std::vector<double> whole = m.cell_solid_fraction();
  REQUIRE(whole.size() == 24u * 20u * 16u);
  int nonzero = 0;
  for (const auto& [begin, len] : std::vector<std::pair<std::size_t, std::size_t>>{
           {0, whole.size()}, {0, 1}, {479, 2}, {1000, 3000}, {7000, 680}, {whole.size() - 1, 1}}) {
    std::vector<double> part(len, -1.0);
    m.cell_solid_fraction(begin, part);
    CHECK(std::equal(part.begin(), part.end(), whole.begin() + std::ptrdiff_t(begin)));
    nonzero += std::count_if(part.begin(), part.end(), [](double e) { return e > 0; }) > 0;
  }
  CHECK(nonzero >= 3);  // the slabs hold grains
  std::vector<double> beyond(2);
  CHECK_THROWS_AS(m.cell_solid_fraction(whole.size() - 1, beyond), std::out_of_range);
}

TEST_CASE("particle map - more than 255 grains in a cell, or a grain wider than a periodic box, is refused") {
  // The tables keep a cell's count in one byte and a slot's periodic image in 2 bits an
  // axis: what does not fit is an input the coupling cannot resolve, refused with why.
  lbm::Lattice lat{{4, 4, 4}};
  lat.finalize();
  for (const int grains : {255, 256}) {
    dem::ParticleStore p;
    for (int i = 0; i < grains; ++i) p.add(i, 0, Vec3(1.5, 1.5, 1.5), 0.3, 2500);  // all in cell (1, 1, 1)
    ParticleMap m(lat, options());
    if (grains == 255) {
      m.update(p, 0.8);
      CHECK(m.entries() == 255);
      CHECK(m.coverage(lat.index(1, 1, 1)).grains == 255);
    } else {
      CHECK_THROWS_WITH_AS(m.update(p, 0.8), doctest::Contains("more than 255 grains cover one lattice cell"),
                           InputError);
    }
  }
  lbm::Lattice thin{{8, 16, 16}};  // periodic in x and y
  thin.set_face(lbm::Face::z_min, lbm::solid_flag);
  thin.set_face(lbm::Face::z_max, lbm::solid_flag);
  thin.finalize();
  for (const double radius : {1.9, 11.0}) {  // reaches the next image along x; beyond it
    dem::ParticleStore p;
    p.add(0, 0, Vec3(0.5, 8.0, 8.0), radius, 2500);
    ParticleMap m(thin, options());
    if (radius < 2) {
      m.update(p, 0.8);
      CHECK(m.entries() > 0);
    } else {
      CHECK_THROWS_WITH_AS(m.update(p, 0.8), doctest::Contains("larger than the periodic fluid box along axis x"),
                           InputError);
    }
  }
}

TEST_CASE("particle map - a remap distance skips grains that moved less - 0 remaps any motion") {
  Scene s;
  ParticleMap exact(s.lat, options(0)), lagging(s.lat, options(0.1));
  exact.update(s.p, 0.8);
  lagging.update(s.p, 0.8);
  s.p.x[3] += Vec3(0.05, 0, 0);   // below 0.1 cells
  s.p.x[7] += Vec3(0, 0.15, 0);   // above
  s.p.x[9] += Vec3(1e-12, 0, 0);  // a bit
  CHECK(exact.update(s.p, 0.8) == 3);
  CHECK(lagging.update(s.p, 0.8) == 1);
  s.p.x[3] += Vec3(0.06, 0, 0);  // now 0.11 cells from where it was mapped
  CHECK(lagging.update(s.p, 0.8) == 1);
  CHECK(lagging.mapped_positions()[3] == s.p.x[3]);
}

TEST_CASE("particle map - a reorder of the same grains (the DEM's sort by cell) keeps their covers, remaps none") {
  Scene s;
  ParticleMap m(s.lat, options(0.1));
  m.update(s.p, 0.8);
  s.p.x[5] += Vec3(0.05, 0, 0);  // below the remap distance: its cover lags, and must keep lagging
  CHECK(m.update(s.p, 0.8) == 0);
  const Index rebuilds = m.full_rebuilds();
  std::vector<std::int32_t> order(s.p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::int32_t((7 * i + 3) % order.size());
  s.p.permute(order);
  CHECK(m.update(s.p, 0.8) == 0);  // nothing moved: nothing remapped, the covers follow the grains
  CHECK(m.full_rebuilds() == rebuilds);  // the tables are relabelled in place, not rebuilt
  std::mt19937 rng(5);
  random_velocities(s.p, rng);
  m.set_solid_velocities(s.p, 1.0);
  // The same tables as a map built from the positions the covers were mapped at, in the new order.
  dem::ParticleStore at_mapped = s.p;
  at_mapped.x = m.mapped_positions();
  ParticleMap fresh(s.lat, options(0.1));
  fresh.update(at_mapped, 0.8);
  fresh.set_solid_velocities(s.p, 1.0);
  CHECK(m.entries() == fresh.entries());
  CHECK(m.cell_solid_fraction() == fresh.cell_solid_fraction());
  CHECK(m.kernel_view() == fresh.kernel_view());
  // the grain that had moved a little is still mapped where it was
  for (std::size_t i = 0; i < s.p.size(); ++i)
    if (s.p.id[i] == 5) CHECK(m.mapped_positions()[i] != s.p.x[i]);
}

TEST_CASE("coupled run with a remap distance - the same bits for 1 and 2 threads and after a restart") {
  // 40 grains in a box with a driven flow: they drift, a few at a time pass the remap
  // distance, so the tables are updated cell by cell.
  std::vector<Sphere> sp;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5), ur(1.6, 2.4);
  for (int i = 0; i < 40; ++i)  // on a grid of 6 cells, apart
    sp.push_back({Vec3(3 + 6 * (i % 4) + jitter(rng), 3 + 6 * (i / 4 % 4) + jitter(rng), 4 + 8 * (i / 16) + jitter(rng)), ur(rng)});
  CouplingOptions opt;
  opt.remap_distance = 0.02;
  opt.body_force = {2e3, 0, 0};
  const auto make = [&] { return make_cube(24, sp, opt, lbm::CollisionKind::trt, 0.8); };
  const auto run = [&](int threads, Index steps) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    CoupledSystem sys = make();
    sys.run(steps);
    return std::make_tuple(sys.hydro_force(), sys.lattice().save_populations(), sys.dem().particles().x);
  };
  const auto a = run(1, 30), b = run(2, 30);
  CHECK(std::get<0>(a) == std::get<0>(b));
  CHECK(std::get<1>(a) == std::get<1>(b));
  CHECK(std::get<2>(a) == std::get<2>(b));

  CoupledSystem first = make();
  first.run(15);
  Checkpoint cp;
  first.save(cp);
  const auto path = std::filesystem::temp_directory_path() /
                    ("softsand_particle_map_restart_" + std::to_string(::getpid()) + ".h5");
  cp.save(path);
  CoupledSystem second = make();
  second.restore(Checkpoint::load(path));
  std::filesystem::remove(path);
  first.run(15);
  second.run(15);
  CHECK(first.lattice().save_populations() == std::get<1>(a));
  CHECK(second.lattice().save_populations() == std::get<1>(a));
  CHECK(second.hydro_force() == std::get<0>(a));
  CHECK(second.dem().particles().x == std::get<2>(a));
  // The grains drifted: some are mapped where they were (within the remap distance),
  // so the run differs from the exact one (remap distance 0).
  double lag = 0;
  const auto& mapped = second.map().mapped_positions();
  for (std::size_t i = 0; i < mapped.size(); ++i)
    lag = std::max(lag, (second.dem().particles().x[i] - mapped[i]).norm() / test_dx);
  MESSAGE("largest lag of a grain behind its cover: " << lag << " cells");
  CHECK(lag > 0);
  opt.remap_distance = 0;
  CoupledSystem exact = make();
  exact.run(30);
  CHECK(exact.lattice().save_populations() != std::get<1>(a));
}

TEST_CASE("particle map - reorders with grains moving between them give the tables of a full rebuild") {
  // As the DEM does it: a sort by cell at a list rebuild, some grains moved since the last
  // update; the relabelled, incrementally updated tables equal a fresh map's, every round.
  Scene s;
  ParticleMap inc(s.lat, options());
  inc.update(s.p, 0.8);
  std::mt19937 rng(17);
  std::normal_distribution<double> step(0, 0.3);
  std::uniform_int_distribution<int> pick(0, 39);
  for (int round = 0; round < 12; ++round) {
    for (int m = 0; m < 3; ++m) {
      Vec3& x = s.p.x[std::size_t(pick(rng))];
      x += Vec3(step(rng), step(rng), step(rng));
      x.x() = std::fmod(x.x() + 24, 24.0);
      x.y() = std::fmod(x.y() + 20, 20.0);
      x.z() = std::clamp(x.z(), 1.0, 15.0);
    }
    std::vector<std::int32_t> order(s.p.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    s.p.permute(order);
    const Index remapped = inc.update(s.p, 0.8);
    CHECK(remapped >= 1);
    CHECK(remapped <= 3);
    random_velocities(s.p, rng);
    inc.set_solid_velocities(s.p, 1.0);
    check_same_as_fresh_map(inc, s);
  }
  CHECK(inc.full_rebuilds() == 1);  // only the first mapping
}

TEST_SUITE_END();
