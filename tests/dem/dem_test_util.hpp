#pragma once
// Shared helpers of the DEM tests: the LIGGGHTS reference numbers and small scenes.
#include "dem/collision_recorder.hpp"
#include "dem/dem_system.hpp"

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

using softsand::dem::CollisionRecorder;

}  // namespace softsand::dem::test
