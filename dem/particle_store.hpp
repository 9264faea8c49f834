#pragma once
// Particles as a structure of arrays. A particle's index changes (spatial sorting,
// deletion); its id never does. Contact history is keyed by ids.
//
// Fields (SI): id, type (material type), radius (m), mass (kg), inertia (kg m^2, solid
// sphere 2/5 m R^2), x (m), v (m/s), omega (rad/s), f (N), torque (N m), x_ref (position at
// the last neighbour build, m). ext_f / ext_torque are extra forces added every step (the
// fluid coupling's hydrodynamic force); they stay empty (no memory, no work) unless used.
#include "core/error.hpp"
#include "core/types.hpp"

#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

namespace softsand::dem {

struct ParticleStore {
  std::vector<Index> id;
  std::vector<std::int32_t> type;
  std::vector<Real> radius, mass, inertia;
  std::vector<Vec3> x, v, omega, f, torque, x_ref;
  std::vector<Vec3> ext_f, ext_torque;  // empty unless enabled

  std::size_t size() const { return id.size(); }
  bool empty() const { return id.empty(); }

  static Real sphere_mass(Real radius, Real density) {
    return density * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;
  }

  // Appends a particle; refuses a non-positive radius or density and non-finite values.
  void add(Index pid, int ptype, const Vec3& pos, Real rad, Real density, const Vec3& vel = Vec3::Zero(),
           const Vec3& omg = Vec3::Zero()) {
    if (!(rad > 0) || !std::isfinite(rad))
      throw InputError("dem: particle " + std::to_string(pid) + " has radius " + std::to_string(rad) +
                       " m; the radius must be > 0");
    if (!(density > 0)) throw InputError("dem: particle " + std::to_string(pid) + ": density must be > 0");
    if (!pos.allFinite() || !vel.allFinite() || !omg.allFinite())
      throw InputError("dem: particle " + std::to_string(pid) + " has a non-finite position or velocity");
    if (ptype < 0) throw InputError("dem: particle " + std::to_string(pid) + " has a negative type");
    const Real m = sphere_mass(rad, density);
    id.push_back(pid);
    type.push_back(ptype);
    radius.push_back(rad);
    mass.push_back(m);
    inertia.push_back(0.4 * m * rad * rad);
    x.push_back(pos);
    v.push_back(vel);
    omega.push_back(omg);
    f.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    x_ref.push_back(pos);
    if (!ext_f.empty()) {
      ext_f.push_back(Vec3::Zero());
      ext_torque.push_back(Vec3::Zero());
    }
  }

  // Sets a new radius keeping the density (mass and inertia follow).
  void set_radius(std::size_t i, Real rad) {
    const Real density = mass[i] / sphere_mass(radius[i], 1.0);
    radius[i] = rad;
    mass[i] = sphere_mass(rad, density);
    inertia[i] = 0.4 * mass[i] * rad * rad;
  }

  void enable_external_forces() {
    if (ext_f.empty()) {
      ext_f.assign(size(), Vec3::Zero());
      ext_torque.assign(size(), Vec3::Zero());
    }
  }

  // Keeps particles with keep[i] != 0, in order.
  void compact(const std::vector<char>& keep) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < size(); ++i) {
      if (!keep[i]) continue;
      if (k != i) move_one(i, k);
      ++k;
    }
    resize(k);
  }

  // New order: particle new_i was old order[new_i].
  void permute(const std::vector<std::int32_t>& order) {
    permute_vec(id, order);
    permute_vec(type, order);
    permute_vec(radius, order);
    permute_vec(mass, order);
    permute_vec(inertia, order);
    permute_vec(x, order);
    permute_vec(v, order);
    permute_vec(omega, order);
    permute_vec(f, order);
    permute_vec(torque, order);
    permute_vec(x_ref, order);
    if (!ext_f.empty()) {
      permute_vec(ext_f, order);
      permute_vec(ext_torque, order);
    }
  }

  void reserve(std::size_t n) {
    id.reserve(n); type.reserve(n); radius.reserve(n); mass.reserve(n); inertia.reserve(n);
    x.reserve(n); v.reserve(n); omega.reserve(n); f.reserve(n); torque.reserve(n); x_ref.reserve(n);
  }

  // Bytes held (capacities, not sizes).
  std::size_t bytes() const {
    return id.capacity() * sizeof(Index) + type.capacity() * sizeof(std::int32_t) +
           (radius.capacity() + mass.capacity() + inertia.capacity()) * sizeof(Real) +
           (x.capacity() + v.capacity() + omega.capacity() + f.capacity() + torque.capacity() + x_ref.capacity() +
            ext_f.capacity() + ext_torque.capacity()) * sizeof(Vec3);
  }

 private:
  void move_one(std::size_t from, std::size_t to) {
    id[to] = id[from]; type[to] = type[from]; radius[to] = radius[from]; mass[to] = mass[from];
    inertia[to] = inertia[from]; x[to] = x[from]; v[to] = v[from]; omega[to] = omega[from];
    f[to] = f[from]; torque[to] = torque[from]; x_ref[to] = x_ref[from];
    if (!ext_f.empty()) { ext_f[to] = ext_f[from]; ext_torque[to] = ext_torque[from]; }
  }
  void resize(std::size_t n) {
    id.resize(n); type.resize(n); radius.resize(n); mass.resize(n); inertia.resize(n);
    x.resize(n); v.resize(n); omega.resize(n); f.resize(n); torque.resize(n); x_ref.resize(n);
    if (!ext_f.empty()) { ext_f.resize(n); ext_torque.resize(n); }
  }
  template <class T>
  static void permute_vec(std::vector<T>& a, const std::vector<std::int32_t>& order) {
    std::vector<T> b(a.size());
    for (std::size_t k = 0; k < order.size(); ++k) b[k] = a[static_cast<std::size_t>(order[k])];
    a.swap(b);
  }
};

}  // namespace softsand::dem
