#include "dem/contact_law.hpp"

#include "core/error.hpp"

namespace softsand::dem {

std::string describe(const ContactLaw& law) {
  std::string s;
  s += slot_name(NormalSlots{}, law.normal);
  s += " tangential ";
  s += slot_name(TangentialSlots{}, law.tangential);
  s += " cohesion ";
  s += slot_name(CohesionSlots{}, law.cohesion);
  s += " rolling ";
  s += slot_name(RollingSlots{}, law.rolling);
  return s;
}

std::optional<Real> equilibrium_overlap(const ContactLaw& law, const PairCoeffs& c, Real ri, Real rj, Real load,
                                        Real upper) {
  const Real reff = rj > 0 ? ri * rj / (ri + rj) : ri;
  return visit_normal(law, [&]<class N>(std::type_identity<N>) -> std::optional<Real> {
    return with_slot(CohesionSlots{}, law.cohesion, [&]<class C>(std::type_identity<C>) -> std::optional<Real> {
      auto excess = [&](Real d) { return N::elastic_force(c, reff, d) - c.cohesion * C::area(ri, rj, d) - load; };
      if (excess(upper) < 0) return std::nullopt;
      Real lo = 0, hi = upper;
      for (int k = 0; k < 200; ++k) {
        const Real mid = 0.5 * (lo + hi);
        (excess(mid) < 0 ? lo : hi) = mid;
      }
      return hi;
    });
  });
}

void check_cohesion_balance(const ContactLaw& law, const MaterialTable& m) {
  if (law.cohesion == 0) return;
  for (const bool wall : {false, true})
    for (const PairCoeffs& c : wall ? m.pw_table() : m.pp_table()) {
      if (!(c.cohesion > 0)) continue;
      const Real rj = wall ? 0.0 : 1.0, reff = wall ? 1.0 : 0.5;
      if (equilibrium_overlap(law, c, 1.0, rj, 0.0, 0.5 * reff)) continue;
      // The largest cohesion that still balances, for the message.
      Real lo = 0, hi = c.cohesion;
      for (int k = 0; k < 60; ++k) {
        PairCoeffs t = c;
        t.cohesion = 0.5 * (lo + hi);
        (equilibrium_overlap(law, t, 1.0, rj, 0.0, 0.5 * reff) ? lo : hi) = t.cohesion;
      }
      throw InputError("dem: cohesion energy density " + std::to_string(c.cohesion) + " Pa is too strong for Y* = " +
                       std::to_string(c.y_eff) + " Pa with the " + std::string(slot_name(NormalSlots{}, law.normal)) +
                       " normal law: the repulsion balances it only beyond an overlap of R*/2 (grains would fuse "
                       "and blow apart); keep Ch below " + std::to_string(lo) + " Pa");
    }
}

}  // namespace softsand::dem
