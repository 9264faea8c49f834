// The time step taken from the pack itself: the contact stability limit and the adaptive step.
#include "dem/dem_system.hpp"
#include "dem/insertion.hpp"
#include "dem/time_step.hpp"
#include "core/rng.hpp"
#include "dem_test_util.hpp"

#include <doctest/doctest.h>
// ctest label (tests/CMakeLists.txt); slow validation cases carry "physics" instead.
TEST_SUITE_BEGIN("unit");
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <limits>

using namespace softsand;
using namespace softsand::dem;

namespace {

// The cohesive settling pack of the determinism tests (dem_test_util.hpp).
DemSystem settling_pack(Index n, double dt) { return test::walled_scene(n, dt); }

bool same_doubles(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("contact stability limit: one contact equals the assumed-packing estimate at z = 1") {
  // Two equal spheres pressed together at a known overlap, at rest.
  const double r = 0.6e-3, overlap = 0.02 * r;
  DemSettings st;
  st.dt = 1e-7;
  const MaterialTable mt = test::paper_material(0.055, 0.7);
  DemSystem s(test::box_domain(0.01), mt, st);
  s.add_particle(0, 0, Vec3(-(r - overlap / 2), 0, 0), r);
  s.add_particle(1, 0, Vec3(r - overlap / 2, 0, 0), r);
  s.setup();
  const ContactStepLimit c = contact_stability_limit(s);
  TimeStepOptions opt;
  opt.coordination = 1;
  opt.overlap_ratio = overlap / r;
  const TimeStepReport est = recommend_time_step(mt, r, r, opt);
  CHECK(c.contacts == 1);
  CHECK(c.limit_normal == doctest::Approx(est.limit_normal).epsilon(1e-9));
  CHECK(c.limit_tangential == doctest::Approx(est.limit_tangential).epsilon(1e-9));
  CHECK(c.limit == doctest::Approx(est.limit).epsilon(1e-9));
  // Deeper overlap: stiffer contact, smaller limit (Sn ~ sqrt(delta): limit ~ delta^-1/4).
  DemSystem s2(test::box_domain(0.01), mt, st);
  s2.add_particle(0, 0, Vec3(-(r - 2 * overlap), 0, 0), r);
  s2.add_particle(1, 0, Vec3(r - 2 * overlap, 0, 0), r);
  s2.setup();
  CHECK(contact_stability_limit(s2).limit == doctest::Approx(c.limit * std::pow(4.0, -0.25)).epsilon(1e-9));
  // No contact: no limit from contacts.
  DemSystem apart(test::box_domain(0.01), mt, st);
  apart.add_particle(0, 0, Vec3(-2 * r, 0, 0), r);
  apart.add_particle(1, 0, Vec3(2 * r, 0, 0), r);
  apart.setup();
  CHECK(std::isinf(contact_stability_limit(apart).limit));
}

TEST_CASE("adaptive step: growth bound, safety, cap, and a falling limit followed at once") {
  AdaptiveStepOptions o;
  o.safety = 0.7;
  o.max_growth = 1.1;
  o.dt_max = 3.0;
  const AdaptiveTimeStep a(o);
  CHECK(a.next_dt(1.0, std::numeric_limits<double>::infinity()) == doctest::Approx(1.1));
  CHECK(a.next_dt(2.9, std::numeric_limits<double>::infinity()) == doctest::Approx(3.0));
  CHECK(a.next_dt(1.0, 1.0) == doctest::Approx(0.7));
  CHECK(a.next_dt(1.0, 1.5) == doctest::Approx(1.05));
  o.every = 0;
  CHECK_THROWS_AS(AdaptiveTimeStep{o}, InputError);
}

TEST_CASE("adaptive step on a settling cohesive pack: same steps at 1 and 2 threads, restart bit for bit") {
  const DemSystem base = settling_pack(1200, 1e-6);
  AdaptiveStepOptions o;
  o.every = 20;
  o.dt_max = 8e-6;
  auto run = [&](int threads, DemSystem s, Index steps, std::vector<double>& dts) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      AdaptiveTimeStep a(o);
      for (Index k = 0; k < steps; ++k) {
        s.step();
        a.after_step(s);
        dts.push_back(s.settings().dt);
      }
    });
    return s;
  };
  std::vector<double> d1, d2;
  const DemSystem s1 = run(1, base, 600, d1);
  const DemSystem s2 = run(2, base, 600, d2);
  CHECK(same_doubles(d1, d2));
  CHECK(same_doubles(s1.state().x, s2.state().x));
  CHECK(same_doubles(s1.state().v, s2.state().v));
  // The step moved: it grew from 1e-6 s (bounded by 1.1x per update) and stayed below the
  // safety x limit of the contacts at the last update.
  const double dt_end = d1.back();
  MESSAGE("adaptive dt after 600 steps: " << dt_end << " s, limit from contacts " << contact_stability_limit(s1).limit);
  CHECK(dt_end > 1e-6);
  for (std::size_t k = 1; k < d1.size(); ++k) CHECK(d1[k] <= 1.1 * d1[k - 1] * (1 + 1e-15));
  CHECK(contact_stability_limit(s1).contacts > 100);

  // Restart: the state and the dt of step 300 continue as the uninterrupted run.
  std::vector<double> da, db;
  DemSystem a = run(1, base, 300, da);
  DemSystem b = settling_pack(1200, 1e-6);
  b.set_state(a.state());
  b.set_time_step(a.settings().dt);
  const DemSystem b_end = run(1, b, 300, db);
  da.insert(da.end(), db.begin(), db.end());
  CHECK(same_doubles(da, d1));
  CHECK(same_doubles(b_end.state().x, s1.state().x));
}
