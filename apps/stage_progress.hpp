#pragma once
// What a stage in progress has accumulated, kept by the scene (not in the loop's locals) so
// that a checkpoint taken on a signal resumes the stage exactly where it stopped. Saved
// under "stage/" with one named entry per field.
#include "apps/loading_rise.hpp"
#include "core/checkpoint.hpp"
#include "core/types.hpp"

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

namespace softsand::app {

// A servo target moving linearly from `from` to `to` (N) over [t0, t0 + duration].
struct ServoRamp {
  double from = 0, to = 0, t0 = 0, duration = 0;
};

// The highest axial stress recorded in a strain stage so far.
struct StressPeak {
  double stress = -1e300;  // Pa (below any stress: the first step sets it)
  double strain = 0;
  double time = 0;  // s, absolute simulated time
  // The sample at the peak (particles_peak.vtp, the broken-bond fraction) is taken at the
  // first recorded row after the peak rose: not at every step of a rising curve.
  bool snapshot_pending = false;
  double broken_bond_fraction = -1;  // at that snapshot (-1: no bonds, or none taken)
  // The rising curve from every step (initial stress, E50). Empty when resumed from a
  // checkpoint written before it was kept: then neither is reported.
  LoadingRise rise;
  bool rise_missing = false;
  // A section through the sample at that snapshot, for its damage picture: per grain in the
  // section its horizontal and vertical coordinates, radius and loading damage (4 values).
  std::vector<double> section;
};

struct StageProgress {
  bool active = false;
  std::int64_t stage = -1;
  Index steps = 0;
  double t0 = 0;  // simulated time at the start of the stage, s
  // The strain wall (-1: none), the reference height h0 and the wall's origin at the start.
  Index strain_wall = -1;
  double h0 = 0;
  Vec3 strain_origin = Vec3::Zero();
  StressPeak peak;
  double dt_min = 1e300, dt_max = 0;      // time steps taken in the stage, s
  std::vector<std::vector<double>> rows;  // CSV rows so far
  nlohmann::json entry;                   // summary entry so far (settings applied, deletions)
  std::map<Index, ServoRamp> ramps;       // servo ramps of the stage, by wall id
  // Fluid stages: every grain's id and centre at the start (the grains displaced by the
  // injection are counted against them).
  std::vector<std::int64_t> start_ids;
  std::vector<double> start_x;  // 3 per grain

  void save(Checkpoint& ck) const;  // writes stage/active, and the rest when active
  void load(const Checkpoint& ck);  // the inverse; inactive when stage/active is 0
};

}  // namespace softsand::app
