#include "dem/time_step.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "dem/dem_system.hpp"
#include "dem/measure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace softsand::dem {

Real rayleigh_time(Real radius, Real density, Real young, Real poisson) {
  const Real g = young / (2 * (1 + poisson));
  return std::numbers::pi * radius * std::sqrt(density / g) / (0.1631 * poisson + 0.8766);
}

Real damped_central_difference_limit(Real omega, Real zeta) {
  return 2.0 / omega * (std::sqrt(1 + zeta * zeta) - zeta);
}

namespace {

TimeStepReport estimate(const MaterialTable& mt, Real r_min, Real r_mean, Real z, Real overlap, const TimeStepOptions& opt,
                        const std::string& source) {
  if (!(r_min > 0) || !(r_mean >= r_min)) throw InputError("dem: time step estimate needs 0 < r_min <= r_mean");
  TimeStepReport rep;
  rep.rayleigh = std::numeric_limits<Real>::infinity();
  rep.contact_time = rep.limit_normal = rep.limit_tangential = std::numeric_limits<Real>::infinity();
  Real worst_beta = 0;
  for (std::size_t ti = 0; ti < mt.num_types(); ++ti) {
    const Material& m = mt.material(ti);
    rep.rayleigh = std::min(rep.rayleigh, rayleigh_time(r_min, m.density, m.young, m.poisson));
    const Real mmin = ParticleStore::sphere_mass(r_min, m.density);
    for (std::size_t tj = 0; tj < mt.num_types(); ++tj) {
      const PairCoeffs& c = mt.pp(ti, tj);
      worst_beta = std::min(worst_beta, c.beta);
      const Real mj = ParticleStore::sphere_mass(r_min, mt.material(tj).density);
      const Real reff = r_min * r_mean / (r_min + r_mean);
      const Real delta = overlap * r_mean;
      Real sn = 0, zeta_n = 0;
      visit_normal(opt.contact, [&]<class N>(std::type_identity<N>) {
        rep.contact_time =
            std::min(rep.contact_time, N::contact_time(c, 0.5 * r_min, mmin * mj / (mmin + mj), opt.impact_speed));
        sn = N::stiffness(c, reff, delta);
        zeta_n = N::damping_ratio(c);
      });
      const Real st = c.st_over_sn * sn;
      rep.zeta_normal = std::max(rep.zeta_normal, zeta_n);
      const Real zeta_t = std::sqrt(3.5) * zeta_n;
      const Real wn = std::sqrt(2 * z * sn / mmin);
      const Real wt = std::sqrt(2 * z * 3.5 * st / mmin);
      rep.limit_normal = std::min(rep.limit_normal, damped_central_difference_limit(wn, zeta_n));
      rep.limit_tangential = std::min(rep.limit_tangential, damped_central_difference_limit(wt, zeta_t));
    }
  }
  rep.limit = std::min(rep.limit_normal, rep.limit_tangential);
  rep.recommended = std::min(opt.safety * rep.limit, rep.contact_time / 20.0);
  rep.coordination = z;
  rep.overlap_ratio = overlap;
  rep.normal_law = std::string(slot_name(NormalSlots{}, opt.contact.normal));
  std::ostringstream s;
  s.precision(4);
  s << "DEM time step (" << source << "):\n"
    << "  Rayleigh time t_R (smallest radius " << r_min << " m): " << rep.rayleigh << " s\n"
    << "  contact time (" << slot_name(NormalSlots{}, opt.contact.normal) << ") at " << opt.impact_speed << " m/s: " << rep.contact_time << " s\n"
    << "  stability limit of the damped multi-contact system (z = " << z << ", overlap " << overlap * 100
    << "% of the mean radius, beta = " << worst_beta << "):\n"
    << "    normal branch     " << rep.limit_normal << " s = " << rep.limit_normal / rep.rayleigh << " t_R\n"
    << "    tangential branch " << rep.limit_tangential << " s = " << rep.limit_tangential / rep.rayleigh << " t_R\n"
    << "  recommended dt = " << rep.recommended << " s = " << rep.recommended / rep.rayleigh << " t_R (safety "
    << opt.safety << " x limit, and <= t_c/20)\n"
    << "  note: dense, strongly damped packs are unstable well below the usual 20% of t_R: the limit falls with\n"
    << "  the number of contacts and with damping (LIGGGHTS, e = 0.055, z ~ 5: blow-up at 0.21 t_R).\n";
  rep.zeta_tangential = std::sqrt(3.5) * rep.zeta_normal;
  rep.text = s.str();
  return rep;
}

}  // namespace

TimeStepReport recommend_time_step(const MaterialTable& materials, Real r_min, Real r_mean, const TimeStepOptions& opt) {
  return estimate(materials, r_min, r_mean, opt.coordination, opt.overlap_ratio, opt, "assumed dense packing");
}

TimeStepReport recommend_time_step(const DemSystem& system, const TimeStepOptions& opt) {
  const ParticleStore& p = system.particles();
  if (p.empty()) throw InputError("dem: time step estimate needs particles");
  Real rmin = p.radius[0], rsum = 0;
  for (Real r : p.radius) {
    rmin = std::min(rmin, r);
    rsum += r;
  }
  const Real rmean = rsum / static_cast<Real>(p.size());
  Real z = opt.coordination, overlap = opt.overlap_ratio;
  std::string source = "assumed dense packing";
  const PairList& L = system.pairs();
  Real dsum = 0;
  std::size_t nc = 0;
  for (const PairList::Rec& r : L.rec)
    if (r.dn > 0) {
      dsum += r.dn;
      ++nc;
    }
  if (nc > 0) {
    z = std::max(opt.coordination, 2.0 * static_cast<Real>(nc) / static_cast<Real>(p.size()));
    overlap = std::max(overlap, dsum / static_cast<Real>(nc) / rmean);
    source = "current packing (measured mean overlap; coordination max(measured, assumed))";
  }
  TimeStepOptions o = opt;
  o.contact = system.settings().contact;
  return estimate(system.materials(), rmin, rmean, z, overlap, o, source);
}

namespace {

template <class N>
ContactStepLimit stability_limit_for(const DemSystem& system) {
  const ParticleStore& p = system.particles();
  const PairList& L = system.pairs();
  const WallContactList& W = system.wall_contacts();
  const MaterialTable& mt = system.materials();
  const std::size_t n = p.size();
  ContactStepLimit out;
  out.limit = out.limit_normal = out.limit_tangential = std::numeric_limits<Real>::infinity();
  if (n == 0 || L.start.size() != n + 1) return out;
  const bool walls = W.p_start.size() == n + 1;
  // The owner of each pair, for the reverse side.
  std::vector<std::int32_t> owner(L.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t k = L.start[i]; k < L.start[i + 1]; ++k) owner[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
  struct Acc {
    Real ln = std::numeric_limits<Real>::infinity(), lt = ln;
    Index contacts = 0;
  };
  constexpr std::size_t block = 1024;
  const std::size_t nb = (n + block - 1) / block;
  std::vector<Acc> acc(nb);
  parallel_for(
      nb,
      [&](std::size_t b) {
        Acc a;
        for (std::size_t i = b * block; i < std::min(n, (b + 1) * block); ++i) {
          const Real mi = p.mass[i];
          const std::size_t ti = static_cast<std::size_t>(p.type[i]);
          Real kn = 0, kt = 0, damp = 0;
          auto pair = [&](std::size_t q, std::size_t other) {
            const Real dn = L.rec[q].dn;
            if (!(dn > 0)) return;
            const PairCoeffs& c = mt.pp(ti, static_cast<std::size_t>(p.type[other]));
            const Real reff = p.radius[i] * p.radius[other] / (p.radius[i] + p.radius[other]);
            const Real sn = N::stiffness(c, reff, dn);
            const Real w = 1 / mi + 1 / std::sqrt(mi * p.mass[other]);
            kn += sn * w;
            kt += c.st_over_sn * sn * w;
            damp = std::max(damp, N::damping_ratio(c));
          };
          for (std::int32_t k = L.start[i]; k < L.start[i + 1]; ++k) {
            const std::size_t q = static_cast<std::size_t>(k);
            pair(q, static_cast<std::size_t>(L.j[q]));
            a.contacts += L.rec[q].dn > 0;
          }
          for (std::int32_t k = L.rev_start[i]; k < L.rev_start[i + 1]; ++k) {
            const std::size_t q = static_cast<std::size_t>(L.rev[static_cast<std::size_t>(k)]);
            pair(q, static_cast<std::size_t>(owner[q]));
          }
          if (walls)
            for (std::int32_t k = W.p_start[i]; k < W.p_start[i + 1]; ++k) {
              const std::size_t e = static_cast<std::size_t>(W.p_list[static_cast<std::size_t>(k)]);
              if (!(W.dn[e] > 0)) continue;
              ++a.contacts;
              std::size_t w = 0;
              while (w + 1 < W.wall_start.size() && static_cast<std::size_t>(W.wall_start[w + 1]) <= e) ++w;
              const PairCoeffs& c = mt.pw(ti, static_cast<std::size_t>(system.walls()[w].material_type));
              const Real sn = N::stiffness(c, p.radius[i], W.dn[e]);
              kn += sn / mi;
              kt += c.st_over_sn * sn / mi;
              damp = std::max(damp, N::damping_ratio(c));
            }
          if (kn <= 0) continue;
          const Real zeta_n = damp, zeta_t = std::sqrt(3.5) * zeta_n;
          a.ln = std::min(a.ln, damped_central_difference_limit(std::sqrt(kn), zeta_n));
          a.lt = std::min(a.lt, damped_central_difference_limit(std::sqrt(3.5 * kt), zeta_t));
        }
        acc[b] = a;
      },
      1);
  for (const Acc& a : acc) {
    out.limit_normal = std::min(out.limit_normal, a.ln);
    out.limit_tangential = std::min(out.limit_tangential, a.lt);
    out.contacts += a.contacts;
  }
  out.limit = std::min(out.limit_normal, out.limit_tangential);
  return out;
}

}  // namespace

ContactStepLimit contact_stability_limit(const DemSystem& system) {
  return visit_normal(system.settings().contact,
                      [&]<class N>(std::type_identity<N>) { return stability_limit_for<N>(system); });
}

AdaptiveTimeStep::AdaptiveTimeStep(const AdaptiveStepOptions& opt) : opt_(opt) {
  if (opt_.every < 1) throw InputError("dem: the adaptive time step needs an update interval >= 1 step");
  if (!(opt_.safety > 0 && opt_.safety <= 1)) throw InputError("dem: the adaptive time step safety must be in (0, 1]");
  if (!(opt_.max_growth >= 1)) throw InputError("dem: the adaptive time step growth bound must be >= 1");
  if (!(opt_.dt_max > 0) || !std::isfinite(opt_.dt_max)) throw InputError("dem: the adaptive time step needs dt_max > 0");
}

Real AdaptiveTimeStep::next_dt(Real current, Real limit) const {
  const Real target = std::min(opt_.safety * limit, opt_.dt_max);  // limit may be infinite
  return std::min(target, opt_.max_growth * current);
}

bool AdaptiveTimeStep::after_step(DemSystem& system) {
  if (system.step_count() % opt_.every != 0) return false;
  const Real dt = system.settings().dt;
  const Real next = next_dt(dt, contact_stability_limit(system).limit);
  if (next == dt) return false;
  system.set_time_step(next);
  return true;
}

std::string check_time_step(Real dt, const TimeStepReport& r, StepLimitPolicy policy) {
  std::ostringstream s;
  s.precision(4);
  if (!(dt > 0)) throw InputError("dem: the time step must be > 0");
  if (dt > r.limit) {
    std::ostringstream e;
    e.precision(4);
    e << "time step " << dt << " s (" << dt / r.rayleigh << " t_R) is above the estimated stability limit " << r.limit
      << " s (" << r.limit / r.rayleigh << " t_R) of the damped multi-contact system; the recommended step is "
      << r.recommended << " s. The limit assumes " << r.coordination << " contacts per grain at a typical overlap of "
      << 100 * r.overlap_ratio << "% of the mean radius (" << r.normal_law
      << " contacts stiffen as they deepen), damping ratios " << r.zeta_normal << " (normal) and "
      << r.zeta_tangential << " (tangential-rotational, the restitution's)";
    if (policy == StepLimitPolicy::refuse) throw InputError("dem: " + e.str() + ".\n" + r.text);
    return "warning: " + e.str() + "; running it anyway (policy warn): the watchdog stops a blow-up.";
  }
  if (dt > r.recommended)
    s << "warning: time step " << dt << " s (" << dt / r.rayleigh << " t_R) is above the recommended " << r.recommended
      << " s; dense strongly damped packs may slowly gain energy.";
  else if (dt > r.contact_time / 20)
    s << "warning: time step " << dt << " s resolves a collision at the impact speed with fewer than 20 steps.";
  return s.str();
}

}  // namespace softsand::dem
