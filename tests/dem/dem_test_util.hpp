#pragma once
// Shared helpers of the DEM tests: the LIGGGHTS reference numbers and small scenes.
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

// Overlap history of a collision: zero crossings by linear interpolation between steps
// (as tests/dem/reference/extract.py), maximum overlap.
struct CollisionRecorder {
  double prev_t = 0, prev_d = 0;
  bool started = false;
  double t_in = -1, t_out = -1, max_d = 0;
  void record(double t, double d) {
    if (started) {
      if (prev_d <= 0 && d > 0 && t_in < 0) t_in = prev_t + (0 - prev_d) / (d - prev_d) * (t - prev_t);
      if (prev_d > 0 && d <= 0 && t_in >= 0 && t_out < 0) t_out = prev_t + (0 - prev_d) / (d - prev_d) * (t - prev_t);
    }
    started = true;
    prev_t = t;
    prev_d = d;
    max_d = std::max(max_d, d);
  }
  double contact_time() const { return t_out - t_in; }
};

}  // namespace softsand::dem::test
