#pragma once
// The contact law as a composition of four slots (as LAMMPS GRANULAR's sub-models):
// normal, tangential, cohesion, rolling resistance. Each slot is one header in dem/contact/
// with a struct of static inline functions and a `name`; the lists below are the tables of
// the slots a case file may select. The force passes are templated on the composition
// (`ContactKernel`), so the hot loop has no virtual call or branch per contact; the choice
// is dispatched once per force pass (`visit_contact_law`).
//
// A normal slot provides: springs(c, R*, m*, dn) (kn secant, kt, gamma_n, gamma_t),
// stiffness(c, R*, dn) (tangent dFn/d dn, for the time step), elastic_force(c, R*, dn),
// energy(c, R*, dn) (for measure), damping_ratio(c) (for the time step) and
// contact_time(c, R*, m*, v). The equilibrium overlap under a load and a cohesion is
// equilibrium_overlap() below, one function for every law.
//
// Adding a law: write its header in dem/contact/ (copy the interface of a sibling) and add
// its type to the list of its slot below; the case-file key `contact.<slot>` then accepts
// its name, and every consumer (force passes, time step, energy, balance) uses it.
#include "core/types.hpp"
#include "dem/contact/cohesion_sjkr.hpp"
#include "dem/contact/kinematics.hpp"
#include "dem/contact/normal_hertz.hpp"
#include "dem/contact/normal_linear.hpp"
#include "dem/contact/rolling_cdt.hpp"
#include "dem/contact/tangential_history.hpp"
#include "dem/material.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace softsand::dem {

template <class... Slots>
struct SlotList {
  static constexpr std::size_t size = sizeof...(Slots);
};

// ---- the tables: one row per law ----
using NormalSlots = SlotList<HertzNormal, LinearNormal>;
using TangentialSlots = SlotList<HistoryTangential>;
using CohesionSlots = SlotList<NoCohesion, SjkrCohesion>;
using RollingSlots = SlotList<NoRolling, CdtRolling>;

// The selection: an index into each list. The defaults are LIGGGHTS'
// `pair gran model hertz tangential history cohesion sjkr` (no rolling resistance).
struct ContactLaw {
  std::uint8_t normal = 0;      // hertz
  std::uint8_t tangential = 0;  // history
  std::uint8_t cohesion = 1;    // sjkr
  std::uint8_t rolling = 0;     // none
  bool operator==(const ContactLaw&) const = default;
};

template <class... S>
std::vector<std::string_view> slot_names(SlotList<S...>) {
  return {S::name...};
}
// Index of the slot called `name`, or nullopt.
template <class... S>
std::optional<std::uint8_t> slot_index(SlotList<S...> list, std::string_view name) {
  const std::vector<std::string_view> names = slot_names(list);
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<std::uint8_t>(k);
  return std::nullopt;
}
template <class... S>
std::string_view slot_name(SlotList<S...> list, std::uint8_t index) {
  return slot_names(list).at(index);
}
// "hertz tangential history cohesion sjkr rolling none" (LIGGGHTS' pair style words).
std::string describe(const ContactLaw& law);

// Calls f(std::type_identity<S>{}) for the slot S at `index` of the list.
template <class F, class First, class... Rest>
decltype(auto) with_slot(SlotList<First, Rest...>, std::size_t index, F&& f) {
  if constexpr (sizeof...(Rest) == 0) {
    return f(std::type_identity<First>{});
  } else {
    if (index == 0) return f(std::type_identity<First>{});
    return with_slot(SlotList<Rest...>{}, index - 1, std::forward<F>(f));
  }
}

// One composition, the template argument of the force passes.
template <class N, class T, class C, class R>
struct ContactKernel {
  using Normal = N;
  using Tangential = T;
  using Cohesion = C;
  using Rolling = R;
};

// Calls f(std::type_identity<ContactKernel<...>>{}) for the selected law. `cohesion_active`
// false selects NoCohesion whatever the law (a scene without cohesion runs no cohesion code).
template <class F>
decltype(auto) visit_contact_law(const ContactLaw& law, bool cohesion_active, F&& f) {
  return with_slot(NormalSlots{}, law.normal, [&]<class N>(std::type_identity<N>) -> decltype(auto) {
    return with_slot(TangentialSlots{}, law.tangential, [&]<class T>(std::type_identity<T>) -> decltype(auto) {
      return with_slot(CohesionSlots{}, cohesion_active ? law.cohesion : 0, [&]<class C>(std::type_identity<C>) -> decltype(auto) {
        return with_slot(RollingSlots{}, law.rolling, [&]<class R>(std::type_identity<R>) -> decltype(auto) {
          return f(std::type_identity<ContactKernel<N, T, C, R>>{});
        });
      });
    });
  });
}

// Calls f(std::type_identity<N>{}) for the selected normal slot (time step, energy, balance).
template <class F>
decltype(auto) visit_normal(const ContactLaw& law, F&& f) {
  return with_slot(NormalSlots{}, law.normal, std::forward<F>(f));
}

// The static equilibrium overlap of a contact of spheres ri and rj (rj = 0: a sphere on a
// wall) that carries a compressive load (N) and the law's cohesion at Ch = c.cohesion:
// the smallest overlap above the cohesive root where elastic_force(dn) = load + Ch A(dn)
// (the repulsion must exceed the pull beyond it), A the lens area of the cohesion slot
// (zero for cohesion none). Bisection in (0, upper]; nullopt when the repulsion does not
// balance the pull anywhere below `upper` (the grains would fuse).
std::optional<Real> equilibrium_overlap(const ContactLaw& law, const PairCoeffs& c, Real ri, Real rj, Real load,
                                        Real upper);

// Refuses (InputError) a cohesion that the normal law cannot balance at a sane overlap: for
// two equal spheres (and a sphere on a wall) the repulsion must balance the SJKR pull below
// an overlap of R*/2 (a quarter of the radius of equal spheres); beyond it the grains would
// fuse and then fly apart. Both laws scale with the radius (Hertz, and the linear kn ~ R*),
// so unit radii decide for every size. DemSystem calls it for every new material table.
void check_cohesion_balance(const ContactLaw& law, const MaterialTable& m);

}  // namespace softsand::dem
