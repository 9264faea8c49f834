#include "dem/contact_law.hpp"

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

}  // namespace softsand::dem
