#include "dem/state_io.hpp"

#include <cstdint>
#include <type_traits>
#include <vector>

namespace softsand::dem {

namespace {
// Every field of DemState, named once: the one place to extend when the state grows.
template <class F>
void visit_dem_state(DemState& s, F&& f) {
  f("id", s.id);
  f("type", s.type);
  f("radius", s.radius);
  f("mass", s.mass);
  f("inertia", s.inertia);
  f("x", s.x);
  f("v", s.v);
  f("omega", s.omega);
  f("f", s.f);
  f("torque", s.torque);
  f("x_ref", s.x_ref);
  f("contact_ids", s.contact_ids);
  f("contact_shear", s.contact_shear);
  f("contact_force", s.contact_force);
  f("contact_tor", s.contact_tor);
  f("contact_dn", s.contact_dn);
  f("wall_contact_ids", s.wall_contact_ids);
  f("wall_contact_shear", s.wall_contact_shear);
  f("wall_contact_force", s.wall_contact_force);
  f("wall_contact_torque_p", s.wall_contact_torque_p);
  f("wall_contact_torque_w", s.wall_contact_torque_w);
  f("wall_contact_dn", s.wall_contact_dn);
  f("wall_ids", s.wall_ids);
  f("wall_origin", s.wall_origin);
  f("wall_velocity", s.wall_velocity);
  f("wall_moved", s.wall_moved);
  f("wall_force", s.wall_force);
  f("wall_torque", s.wall_torque);
  f("lost_ids", s.lost_ids);
}
}  // namespace

void put_dem_state(Checkpoint& cp, const std::string& prefix, const DemState& s0) {
  DemState s = s0;
  cp.put_scalar_int(prefix + "step", s.step);
  cp.put_scalar(prefix + "time", s.time);
  cp.put_scalar_int(prefix + "next_id", s.next_id);
  visit_dem_state(s, [&](const char* name, auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if constexpr (std::is_floating_point_v<T>) cp.put(prefix + name, std::vector<double>(v.begin(), v.end()));
    else cp.put(prefix + name, std::vector<std::int64_t>(v.begin(), v.end()));
  });
}

DemState get_dem_state(const Checkpoint& cp, const std::string& prefix) {
  DemState s;
  s.step = cp.scalar_int(prefix + "step");
  s.time = cp.scalar(prefix + "time");
  s.next_id = cp.scalar_int(prefix + "next_id");
  visit_dem_state(s, [&](const char* name, auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if constexpr (std::is_floating_point_v<T>) {
      const auto& a = cp.reals(prefix + name);
      v.assign(a.begin(), a.end());
    } else {
      const auto& a = cp.ints(prefix + name);
      v.clear();
      for (auto x : a) v.push_back(T(x));
    }
  });
  return s;
}

}  // namespace softsand::dem
