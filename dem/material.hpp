#pragma once
// Materials and the per-type-pair contact coefficients derived from them.
//
// Mixing rules are LIGGGHTS' (MODEL_PARAMS::createYeff / createGeff / createBetaEff):
//   1/Y* = (1-nu_i^2)/Y_i + (1-nu_j^2)/Y_j            (= Y/(2(1-nu^2)) for equal materials)
//   1/G* = 2(2-nu_i)(1+nu_i)/Y_i + 2(2-nu_j)(1+nu_j)/Y_j (= Y/(4(2-nu)(1+nu)))
//   beta = ln(e)/sqrt(ln(e)^2 + pi^2), e the restitution of the pair
// Restitution, friction, rolling friction and cohesion are given per pair of types (as
// LIGGGHTS' peratomtypepair properties); by default a pair takes the mean of its two
// materials' values, and `MaterialTable::set_*` overrides one pair. Walls carry a material
// type too and use the same pair values (a wall of type w against grains of type p: pair
// (p, w)), so a frictionless wall is set_friction(p, w, 0); the cohesion energy density is
// kept separately for particle-particle and particle-wall pairs. All values SI.
#include "core/error.hpp"
#include "core/types.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace softsand::dem {

// One material type.
struct Material {
  Real density = 2650.0;      // kg/m^3
  Real young = 1e7;           // Y, Pa
  Real poisson = 0.15;        // nu, -
  Real friction = 0.7;        // mu (default for pairs involving this type), -
  Real restitution = 0.055;   // e (default for pairs involving this type), in (0, 1]
  Real rolling_friction = 0;  // mu_r (rolling law "cdt"; default for pairs involving this type), -
};

// Coefficients of one (type i, type j) pair, derived once; the hot loop reads only these.
struct PairCoeffs {
  Real y_eff = 0;       // Y*, Pa
  Real g_eff = 0;       // G*, Pa
  Real beta = 0;        // ln(e)/sqrt(ln^2 e + pi^2) (<= 0)
  Real damp = 0;        // -2 sqrt(5/6) beta (>= 0): gamma = damp * sqrt(S m*)
  Real st_over_sn = 0;  // St/Sn = 4 G*/Y*
  Real sqrt_st_over_sn = 0;
  Real friction = 0;    // mu
  Real cohesion = 0;    // Ch (SJKR cohesion energy density), Pa
  Real rolling_friction = 0;   // mu_r (rolling law "cdt"), -
  Real linear_kn_per_reff = 0; // normal law "linear": kn = this x R*, Pa (see contact/normal_linear.hpp)
  // Hertz's constant factors, taken once per pair type instead of per contact (4/3 Y*, 2 Y*, 8 G*).
  Real four_thirds_y_eff = 0, two_y_eff = 0, eight_g_eff = 0;
};

inline Real beta_from_restitution(Real e) {
  const Real le = std::log(e);
  return le / std::sqrt(le * le + std::numbers::pi * std::numbers::pi);
}

// Per-type materials and per-pair coefficients, particle-particle and particle-wall.
class MaterialTable {
 public:
  MaterialTable() : MaterialTable(std::vector<Material>{Material{}}) {}
  explicit MaterialTable(std::vector<Material> types) : types_(std::move(types)) {
    if (types_.empty()) throw InputError("dem: at least one material type is required");
    for (std::size_t t = 0; t < types_.size(); ++t) validate(types_[t], t);
    const std::size_t n = types_.size();
    restitution_.assign(n * n, 0);
    friction_.assign(n * n, 0);
    rolling_.assign(n * n, 0);
    coh_pp_.assign(n * n, 0);
    coh_scale_.assign(n * n, 1);
    coh_pw_.assign(n * n, 0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        // Defaults for a mixed pair: the mean of the two (LIGGGHTS wants every pair given;
        // a case file that gives all pairs overrides these).
        restitution_[i * n + j] = 0.5 * (types_[i].restitution + types_[j].restitution);
        friction_[i * n + j] = 0.5 * (types_[i].friction + types_[j].friction);
        rolling_[i * n + j] = 0.5 * (types_[i].rolling_friction + types_[j].rolling_friction);
      }
    derive();
  }

  std::size_t num_types() const { return types_.size(); }
  const Material& material(std::size_t t) const { return types_.at(t); }
  // Coefficients of a particle-particle pair and of a particle (type p) - wall (type w) pair.
  const PairCoeffs& pp(std::size_t ti, std::size_t tj) const { return pp_[ti * types_.size() + tj]; }
  const PairCoeffs& pw(std::size_t tp, std::size_t tw) const { return pw_[tp * types_.size() + tw]; }
  const std::vector<PairCoeffs>& pp_table() const { return pp_; }
  const std::vector<PairCoeffs>& pw_table() const { return pw_; }

  void set_restitution(std::size_t i, std::size_t j, Real e) {
    if (!(e > 0 && e <= 1)) throw InputError("dem: restitution must be in (0, 1], got " + std::to_string(e));
    set_sym(restitution_, i, j, e);
  }
  void set_friction(std::size_t i, std::size_t j, Real mu) {
    if (!(mu >= 0)) throw InputError("dem: friction must be >= 0, got " + std::to_string(mu));
    set_sym(friction_, i, j, mu);
  }
  void set_rolling_friction(std::size_t i, std::size_t j, Real mu_r) {
    if (!(mu_r >= 0)) throw InputError("dem: rolling friction must be >= 0, got " + std::to_string(mu_r));
    set_sym(rolling_, i, j, mu_r);
  }
  // Normal law "linear": kn is the Hertz secant stiffness at an overlap of x R* (x in (0, 1)).
  void set_linear_reference_overlap(Real x) {
    if (!(x > 0 && x < 1)) throw InputError("dem: the linear law's reference overlap must be in (0, 1), got " + std::to_string(x));
    linear_reference_overlap_ = x;
    derive();
  }
  Real linear_reference_overlap() const { return linear_reference_overlap_; }
  // SJKR cohesion energy density between particle types (Pa); may change between stages.
  void set_cohesion(std::size_t i, std::size_t j, Real ch) {
    if (!(ch >= 0)) throw InputError("dem: cohesion energy density must be >= 0, got " + std::to_string(ch));
    set_sym(coh_pp_, i, j, ch);
  }
  // Every particle-particle pair: Ch times the pair's cohesion scale (1 unless set).
  void set_cohesion_all(Real ch) {
    for (std::size_t i = 0; i < num_types(); ++i)
      for (std::size_t j = 0; j < num_types(); ++j) set_cohesion(i, j, ch * coh_scale_[i * num_types() + j]);
  }
  // A per-pair factor on the cohesion that set_cohesion_all gives (e.g. weaker cement
  // between unlike grains); set_cohesion sets a pair's value itself.
  void set_cohesion_scale(std::size_t i, std::size_t j, Real s) {
    if (!(s >= 0)) throw InputError("dem: cohesion scale must be >= 0, got " + std::to_string(s));
    set_sym(coh_scale_, i, j, s);
  }
  Real restitution(std::size_t i, std::size_t j) const { return restitution_.at(i * num_types() + j); }
  Real friction(std::size_t i, std::size_t j) const { return friction_.at(i * num_types() + j); }
  // Cohesion between a particle type and a wall type (Pa).
  void set_wall_cohesion(std::size_t particle_type, std::size_t wall_type, Real ch) {
    if (!(ch >= 0)) throw InputError("dem: wall cohesion energy density must be >= 0");
    check_type(particle_type);
    check_type(wall_type);
    coh_pw_[particle_type * num_types() + wall_type] = ch;
    derive();
  }
  bool any_pp_cohesion() const {
    for (Real c : coh_pp_) if (c > 0) return true;
    return false;
  }
  bool any_pw_cohesion() const {
    for (Real c : coh_pw_) if (c > 0) return true;
    return false;
  }

 private:
  static void validate(const Material& m, std::size_t t) {
    const std::string where = "dem: material type " + std::to_string(t) + ": ";
    if (!(m.density > 0)) throw InputError(where + "density must be > 0");
    if (!(m.young > 0)) throw InputError(where + "Young's modulus must be > 0");
    if (!(m.poisson > -1 && m.poisson < 0.5)) throw InputError(where + "Poisson ratio must be in (-1, 0.5)");
    if (!(m.friction >= 0)) throw InputError(where + "friction must be >= 0");
    if (!(m.restitution > 0 && m.restitution <= 1)) throw InputError(where + "restitution must be in (0, 1]");
    if (!(m.rolling_friction >= 0)) throw InputError(where + "rolling friction must be >= 0");
  }
  void check_type(std::size_t t) const {
    if (t >= num_types())
      throw InputError("dem: material type " + std::to_string(t) + " does not exist (have " +
                       std::to_string(num_types()) + ")");
  }
  void set_sym(std::vector<Real>& v, std::size_t i, std::size_t j, Real x) {
    check_type(i);
    check_type(j);
    v[i * num_types() + j] = x;
    v[j * num_types() + i] = x;
    derive();
  }
  void derive() {
    const std::size_t n = types_.size();
    pp_.assign(n * n, {});
    pw_.assign(n * n, {});
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        const Material& a = types_[i];
        const Material& b = types_[j];
        PairCoeffs c;
        c.y_eff = 1.0 / ((1 - a.poisson * a.poisson) / a.young + (1 - b.poisson * b.poisson) / b.young);
        c.g_eff = 1.0 / (2 * (2 - a.poisson) * (1 + a.poisson) / a.young +
                         2 * (2 - b.poisson) * (1 + b.poisson) / b.young);
        c.beta = beta_from_restitution(restitution_[i * n + j]);
        c.damp = -2.0 * std::sqrt(5.0 / 6.0) * c.beta;
        c.four_thirds_y_eff = (4.0 / 3.0) * c.y_eff;
        c.two_y_eff = 2.0 * c.y_eff;
        c.eight_g_eff = 8.0 * c.g_eff;
        c.st_over_sn = 4.0 * c.g_eff / c.y_eff;
        c.sqrt_st_over_sn = std::sqrt(c.st_over_sn);
        c.friction = friction_[i * n + j];
        c.rolling_friction = rolling_[i * n + j];
        c.linear_kn_per_reff = (4.0 / 3.0) * c.y_eff * std::sqrt(linear_reference_overlap_);
        c.cohesion = coh_pp_[i * n + j];
        pp_[i * n + j] = c;
        c.cohesion = coh_pw_[i * n + j];
        pw_[i * n + j] = c;
      }
  }

  std::vector<Material> types_;
  std::vector<Real> restitution_, friction_, rolling_, coh_pp_, coh_pw_, coh_scale_;  // n*n, row-major
  Real linear_reference_overlap_ = 0.01;
  std::vector<PairCoeffs> pp_, pw_;
};

}  // namespace softsand::dem
