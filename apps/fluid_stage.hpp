#pragma once
// The fluid of a case: the lattice, its boundaries and the coupled LBM-DEM system built
// on the scene's grains when the first fluid stage starts (apps/fluid_case.hpp has the
// case keys). The DemSystem stays the scene's: the coupled system borrows it, so walls,
// measurements and later DEM stages see the same grains.
#include "apps/fluid_case.hpp"
#include "coupling/coupled_system.hpp"
#include "coupling/fracture_area.hpp"
#include "dem/dem_system.hpp"
#include "lbm/stability.hpp"
#include "lbm/units.hpp"

#include <functional>
#include <map>
#include <optional>
#include <memory>
#include <string>
#include <vector>

namespace softsand::app {

// Units, stability and sub-cycling of a fluid section, computed without allocating the
// lattice (for `softsand check` and before a run).
struct FluidPlan {
  lbm::LbmUnits units;
  lbm::StabilityReport stability;
  coupling::SubcyclingReport subcycling;
  std::size_t memory_bytes = 0;  // during the coupled steps: lattice, coupling tables, the process
  double max_pressure_difference = 0;
  std::string text;              // the report for humans
  std::size_t peak_memory_bytes = 0;  // while a checkpoint of the fluid is written
};

// Throws InputError when the setup is refused (stability policy) or impossible.
// dem_dt is the scene's DEM step; mean/min diameter of the grains; stage_pressures any
// pressure a stage will set (for the largest pressure difference).
FluidPlan plan_fluid(const FluidSpec& spec, double dem_dt, double min_diameter, double mean_diameter,
                     std::size_t grains, const std::vector<double>& stage_pressures);

class FluidStage {
 public:
  // behind(name) returns the walls of a named group (plane or rectangle) for
  // `behind_walls` boundaries.
  using WallLookup = std::function<std::vector<const dem::Wall*>(const std::string&)>;
  FluidStage(const FluidSpec& spec, const FluidPlan& plan, dem::DemSystem& dem, const WallLookup& walls);

  coupling::CoupledSystem& system() { return *sys_; }
  const coupling::CoupledSystem& system() const { return *sys_; }
  const FluidSpec& spec() const { return spec_; }

  // Pressure boundaries by name: id, current pressure (Pa), ramps.
  const std::vector<std::string>& pressure_names() const { return pressure_names_; }
  double pressure(const std::string& name) const;
  void set_pressure(const std::string& name, double p);
  void start_ramp(const std::string& name, double to, double t0, double duration);
  void apply_ramps(double t);  // sets each ramped boundary's pressure for time t

  // Volume inflow (m^3/s, into the fluid) through each pressure boundary in the last LBM
  // step, and the rate of change of the fluid volume (mass / rho) over that step.
  std::map<std::string, double> inflow() const;
  double storage_rate(double mass_before) const;
  double fluid_mass() const;  // lattice units

  // Slice k of the lattice as VTK image data: pressure (Pa), velocity (m/s), solid fraction.
  struct Slice {
    std::vector<double> pressure, solid;
    std::vector<std::array<double, 3>> velocity;
  };
  Slice slice(int k) const;

  // The fracture measurement (if the case asks for it): the slice now, the baseline taken
  // when the fluid was built (before any injection), and the area against it.
  bool measures_fracture() const { return grid_.has_value(); }
  coupling::FractureSlice fracture_slice() const;
  const coupling::FractureSlice& fracture_baseline() const { return *before_; }
  coupling::FractureArea fracture_area() const;

  void save(Checkpoint& ck) const;
  void restore(const Checkpoint& ck);

 private:
  FluidSpec spec_;
  std::unique_ptr<coupling::CoupledSystem> sys_;
  std::map<std::string, lbm::Flag> ids_;
  std::vector<std::string> pressure_names_;
  std::map<std::string, double> pressure_;
  struct Ramp { double from, to, t0, duration; };
  std::map<std::string, Ramp> ramps_;
  std::optional<coupling::FractureGrid> grid_;
  std::optional<coupling::FractureSlice> before_;
};

}  // namespace softsand::app
