#pragma once
// The DEM engine: particles, walls, neighbour lists, contact forces and the integrator.
//
// One step (as LIGGGHTS' run loop with fix nve/sphere):
//   1. half kick + drift: v += dt/2 f/m; x += dt v; omega += dt/2 torque/I; walls move
//   2. neighbour rebuild if a particle (or wall) moved more than skin/2 since the last one
//   3. forces: pass 1 over pairs (parallel by owner particle; each pair writes its own force
//      and history), pass 2 over particles (each sums its pairs in a fixed order), the same
//      for wall contacts; wall totals by deterministic_sum
//   4. half kick: v += dt/2 f/m; omega += dt/2 torque/I; servos update their speed
// Results are bitwise identical for any thread count (no atomics, fixed summation orders).
// Cohesion and walls are compile-time branches of the force loops: a scene without
// cohesion (all Ch = 0) or without walls runs none of their code.
//
// Errors: InputError for bad input (particle outside the domain, radius <= 0, ...),
// WatchdogError (an InstabilityError) from the watchdog (non-finite values, runaway overlap
// or motion).
#include "core/types.hpp"
#include "dem/contact_law.hpp"
#include "dem/domain.hpp"
#include "dem/material.hpp"
#include "dem/particle_store.hpp"
#include "dem/region.hpp"
#include "dem/wall.hpp"

#include "core/error.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

namespace softsand::dem {

// What the watchdog throws (a non-finite or runaway particle): an InstabilityError whose
// remedy is a time step below the limit of recommend_time_step().
class WatchdogError : public InstabilityError {
 public:
  using InstabilityError::InstabilityError;
};

// The overlap watchdog's default, for library users and case files alike (time.max_overlap_ratio):
// an overlap above this fraction of the smaller radius stops the run as a blow-up. Soft grains
// such as the paper's Y = 1e7 Pa reach 10-20% physically at 100 kPa, so the limit sits well above.
inline constexpr double kDefaultMaxOverlapRatio = 0.4;

struct DemSettings {
  ContactLaw contact;              // the slots of the contact law (dem/contact_law.hpp); fixed for a system
  Real dt = 0;                     // time step, s (> 0 before stepping; see time_step.hpp)
  Real skin = 2e-4;                // Verlet skin, m
  bool gravity = false;            // the paper's tests run without gravity
  Vec3 g = Vec3(0, 0, -9.81);      // m/s^2
  int watchdog_every = 20;         // steps between full watchdog checks (0: off); runaway
                                   // overlaps are also flagged by the force passes every step
  Real max_overlap_ratio = kDefaultMaxOverlapRatio;  // watchdog: overlap / smaller radius
  Real max_motion_ratio = 0.05;    // watchdog: |v| dt / radius
  // watchdog: kinetic energy growing by more than this factor at each of ke_growth_checks
  // consecutive checks while the fastest particle moves more than 0.5% of its radius per step
  // (exponential growth: a blow-up in progress; free fall or loading grow far slower)
  Real ke_growth_factor = 10.0;
  int ke_growth_checks = 5;
};

// Neighbour pairs (half list) with their contact state. Pairs owned by particle i (the one
// with the smaller index) are [start[i], start[i+1]); rev lists the pairs where i is second.
struct PairList {
  std::vector<std::int32_t> start;     // n + 1
  std::vector<std::int32_t> j;         // partner index
  std::vector<std::uint8_t> shift;     // periodic image code, index into DemSystem shift table
  // Contact state of a pair in one cache line: force on the owner f (N), tor = en x Ft (N;
  // torque on either sphere = -(R - dn/2) tor) and the overlap dn (m; > 0 touching, 0 not,
  // -1 history handed over at a rebuild). All zero when not touching, so pass 2 sums
  // without branches.
  struct alignas(64) Rec { Vec3 f; Vec3 tor; Real dn; };
  std::vector<Vec3> shear;             // tangential history xi, m (as seen from the owner)
  std::vector<Rec> rec;
  std::vector<Vec3> roll;              // rolling-resistance torque on the owner (N m; the partner gets
                                       // the opposite); empty unless the law has a rolling slot
  std::vector<std::int32_t> rev_start; // n + 1
  std::vector<std::int32_t> rev;       // pair indices where the particle is the partner
  std::size_t size() const { return j.size(); }
  std::size_t bytes() const;
};

// Particle-wall candidate contacts, wall-major: wall w's entries are [wall_start[w], wall_start[w+1]).
struct WallContactList {
  std::vector<std::int32_t> wall_start;  // walls + 1
  std::vector<std::int32_t> particle;    // particle index
  std::vector<Vec3> shear, force, torque_p, torque_w;  // history; force and torque on the particle;
                                                       // moment of the wall's reaction about its origin
  std::vector<Real> dn;
  std::vector<std::int32_t> p_start, p_list;  // per particle: its entries, in wall order
  std::size_t size() const { return particle.size(); }
  std::size_t bytes() const;
};

// A particle removed because it left a non-periodic axis of the domain.
struct LostParticle {
  Index id;
  Vec3 x;
  Index step;
};

// Complete mutable state as flat arrays (3 values per vector), for checkpoints. A state
// restored into a DemSystem with the same domain, materials, settings and walls continues
// bit for bit as the run that saved it.
struct DemState {
  Index step = 0;
  Real time = 0;
  std::vector<Index> id;
  std::vector<std::int32_t> type;
  std::vector<Real> radius, mass, inertia;
  std::vector<Real> x, v, omega, f, torque, x_ref;
  // Touching (or history-carrying) pairs: ids (owner, partner) and 3+3+3+1 values each.
  std::vector<Index> contact_ids;  // 2 per contact
  std::vector<Real> contact_shear, contact_force, contact_tor, contact_dn;
  std::vector<Index> wall_contact_ids;  // (particle id, wall id) per contact
  std::vector<Real> wall_contact_shear, wall_contact_force, wall_contact_torque_p, wall_contact_torque_w,
      wall_contact_dn;
  std::vector<Index> wall_ids;
  std::vector<Real> wall_origin, wall_velocity, wall_moved, wall_force, wall_torque;
  std::vector<Index> lost_ids;
  Index next_id = 0;
};

class DemSystem {
 public:
  DemSystem(const Domain& domain, const MaterialTable& materials, const DemSettings& settings);

  // --- particles ---
  // Adds a particle (density from its material type); refuses a radius <= 0, an unknown type,
  // a duplicate id and a centre outside the domain. id < 0 takes the next free id.
  Index add_particle(Index id, int type, const Vec3& x, Real radius, const Vec3& v = Vec3::Zero(),
                     const Vec3& omega = Vec3::Zero());
  const ParticleStore& particles() const { return store_; }
  // Mutable access (e.g. to grow radii or set velocities); the next step rebuilds neighbours.
  ParticleStore& particles_mut() {
    request_rebuild();
    id_set_valid_ = false;  // the caller may change ids
    return store_;
  }
  // External force and torque per particle, in particle order (the fluid's, held over the
  // sub-steps of a coupled step); sizes must match the particles. Unlike particles_mut(),
  // this asks for no neighbour rebuild: a rebuild per coupled step had cost more than the
  // DEM's own sub-steps (coupling/README.md).
  void enable_external_forces() { store_.enable_external_forces(); }
  void set_external_forces(const std::vector<Vec3>& force, const std::vector<Vec3>& torque);
  // Deletes particles inside (or outside) a region; returns their ids. History of the
  // remaining contacts survives; the remaining particles' forces are kept (no re-setup).
  std::vector<Index> delete_particles(const Region& region, bool delete_inside);
  // Particles removed because they left a non-periodic axis (all so far).
  const std::vector<LostParticle>& lost_particles() const { return lost_; }

  // --- walls ---
  Index add_wall(Wall w);  // returns its id
  void remove_wall(Index wall_id);
  Wall& wall(Index wall_id);
  const Wall& wall(Index wall_id) const;
  const std::vector<Wall>& walls() const { return walls_; }

  // --- materials and settings (may change between stages) ---
  void set_materials(const MaterialTable& m);
  const MaterialTable& materials() const { return materials_; }
  const DemSettings& settings() const { return settings_; }
  void set_time_step(Real dt);
  void set_gravity(bool on, const Vec3& g = Vec3(0, 0, -9.81));
  void set_skin(Real skin);
  // Watchdog limits (see DemSettings): overlap / smaller radius and |v| dt / radius.
  void set_watchdog_limits(Real max_overlap_ratio, Real max_motion_ratio) {
    settings_.max_overlap_ratio = max_overlap_ratio;
    settings_.max_motion_ratio = max_motion_ratio;
  }
  const Domain& domain() const { return domain_; }

  // --- running ---
  void step();
  void run(Index nsteps);
  Index step_count() const { return step_; }
  Real time() const { return time_; }
  void request_rebuild() { rebuild_requested_ = true; }
  Index rebuild_count() const { return rebuilds_; }
  // Computes forces now (neighbour list included) without advancing; history not updated
  // (as LIGGGHTS' setup). Called by the first step automatically.
  void setup();

  // --- read-only access for measurements and output ---
  const PairList& pairs() const { return pairs_; }
  const WallContactList& wall_contacts() const { return wcl_; }
  // d = x_i - x_j + shift for pair p owned by i.
  Vec3 pair_vector(std::size_t i, std::size_t p) const {
    return store_.x[i] - store_.x[static_cast<std::size_t>(pairs_.j[p])] + shifts_[pairs_.shift[p]];
  }
  std::size_t wall_index(Index wall_id) const;

  // --- checkpoints ---
  DemState state() const;
  void set_state(const DemState& s);

  // Bytes held by particles, neighbour lists, wall contacts and grid (capacities).
  std::size_t bytes() const;

 private:
  template <class Law> void pair_pass(bool update_history);
  // The default law's pair pass with four contacts per instruction (dem/contact/hertz_history_x4.hpp).
  template <bool Cohesion, bool OneType> void pair_pass_x4(bool update_history);
  template <class Law> void wall_pass(bool update_history);
  template <bool Walls, bool Rolling> void gather(bool kick);
  void compute_forces(bool update_history, bool kick);
  void integrate_first();
  void integrate_second();
  bool needs_rebuild() const;
  void rebuild();
  void collect_history();
  void build_lists(const std::vector<Vec3>& pos, const std::vector<Vec3>& wall_origins);
  void bin(const std::vector<Vec3>& pos);
  void transfer_history();
  void watchdog();
  void check_setup() const;

  Domain domain_;
  MaterialTable materials_;
  DemSettings settings_;
  ParticleStore store_;
  std::vector<Wall> walls_;
  PairList pairs_;
  WallContactList wcl_;
  std::array<Vec3, 27> shifts_;
  std::vector<LostParticle> lost_;

  // cell grid
  std::array<int, 3> ncell_{1, 1, 1};
  Vec3 grid_lo_ = Vec3::Zero(), cell_size_ = Vec3::Ones();
  std::vector<std::int32_t> cell_start_, cell_list_, particle_cell_;

  // history carried across a rebuild: sorted (key, values)
  struct HistEntry { std::uint64_t key; Vec3 shear; };
  std::vector<HistEntry> hist_pp_, hist_pw_;
  std::vector<Real> block_max_;

  Index step_ = 0;
  Real time_ = 0;
  Index next_id_ = 0;
  Index next_wall_id_ = 0;
  Index rebuilds_ = 0;
  Real max_disp2_ = 0;
  Real last_ke_ = -1;
  int ke_growth_run_ = 0;
  bool rebuild_requested_ = true;
  bool forces_valid_ = false;
  // Set by a force pass that saw a runaway overlap; copyable so that DemSystem stays a value.
  struct Alarm {
    std::atomic<bool> raised{false};
    Alarm() = default;
    Alarm(const Alarm& o) : raised(o.raised.load()) {}
    Alarm& operator=(const Alarm& o) {
      raised.store(o.raised.load());
      return *this;
    }
  };
  Alarm overlap_alarm_;
  // Ids present, for the duplicate check of ids given out of order (built on first need,
  // dropped when particles are removed); keeps add_particle O(1) for unordered data files.
  std::unordered_set<Index> id_set_;
  bool id_set_valid_ = false;
};

}  // namespace softsand::dem
