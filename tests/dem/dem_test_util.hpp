#pragma once
// Shared helpers of the DEM tests: the LIGGGHTS reference numbers and small scenes.
#include "apps/studies/collision_recorder.hpp"
#include "dem/dem_system.hpp"
#include "dem/insertion.hpp"
#include "core/rng.hpp"

#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>

namespace softsand::dem::test {

// tests/dem/reference/liggghts_reference.csv: scene,quantity,value,unit.
class Reference {
 public:
  static const Reference& get() {
    static const Reference r;
    return r;
  }
  bool available() const { return !values_.empty(); }
  std::optional<double> value(const std::string& scene, const std::string& quantity) const {
    auto it = values_.find(scene + "/" + quantity);
    if (it == values_.end()) return std::nullopt;
    return it->second;
  }
  std::string path() const { return path_; }

 private:
  Reference() {
    const char* src = std::getenv("SOFTSAND_SOURCE_DIR");
    path_ = std::string(src ? src : "../..") + "/tests/dem/reference/liggghts_reference.csv";
    std::ifstream f(path_);
    std::string line;
    std::getline(f, line);  // header
    while (std::getline(f, line)) {
      std::istringstream s(line);
      std::string scene, q, v;
      if (!std::getline(s, scene, ',') || !std::getline(s, q, ',') || !std::getline(s, v, ',')) continue;
      values_[scene + "/" + q] = std::stod(v);
    }
  }
  std::string path_;
  std::map<std::string, double> values_;
};

// The paper's material with restitution e and friction mu.
inline MaterialTable paper_material(double e, double mu, double cohesion = 0.0) {
  Material m;
  m.restitution = e;
  m.friction = mu;
  MaterialTable t({m});
  if (cohesion > 0) {
    t.set_cohesion_all(cohesion);
    t.set_wall_cohesion(0, 0, cohesion);
  }
  return t;
}

inline Domain box_domain(double half) {
  Domain d;
  d.lo = Vec3::Constant(-half);
  d.hi = Vec3::Constant(half);
  return d;
}

// A cohesive pack (Ch = 2e5 Pa) settling under gravity on a floor below a servo lid, periodic
// in x and y, with random initial speeds: the scene of the determinism and restart tests.
inline DemSystem walled_scene(Index n, double dt = 4e-6) {
  Domain d;
  d.lo = Vec3(0, 0, -0.001);
  d.hi = Vec3(0.016, 0.016, 0.045);
  d.periodic = {true, true, false};
  DemSettings st;
  st.dt = dt;
  st.gravity = true;
  DemSystem s(d, paper_material(0.3, 0.5, 2e5), st);
  s.add_wall(Wall::plane(Vec3::Zero(), Vec3::UnitZ()));
  s.add_wall(Wall::plane(Vec3(0, 0, 0.041), -Vec3::UnitZ()).with_servo({0.5, 0.05, 0.1}));
  InsertionSpec ins;
  ins.region = Region::box(Vec3(0, 0, 0.0), Vec3(0.016, 0.016, 0.040));
  ins.count = n;
  ins.size = SizeDistribution::paper();
  ins.seed = 3;
  insert_particles(s, ins);
  const CounterRng rng(5, 1);
  ParticleStore& p = s.particles_mut();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int a = 0; a < 3; ++a) p.v[i][a] = 0.05 * (2 * rng.uniform(3 * p.id[i] + a) - 1);
  return s;
}

using softsand::dem::CollisionRecorder;

}  // namespace softsand::dem::test
