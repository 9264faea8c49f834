#pragma once
// Particle files.
//
// CSV: header `id,type,x,y,z,radius` optionally followed by `,vx,vy,vz`; SI units; types
// are softsand's 0-based material types. Lines starting with '#' are comments.
//
// LIGGGHTS data files (read_data / write_data, atom_style granular), as LAMMPS defines them:
//   <title line>
//   N atoms
//   T atom types
//   xlo xhi xlo xhi / ylo yhi ylo yhi / zlo zhi zlo zhi
//   Atoms [# granular]
//   id type diameter density x y z [ix iy iz]
//   Velocities
//   id vx vy vz omegax omegay omegaz
// LIGGGHTS ids and types are 1-based: file id/type t is softsand id/type t-1. Written files carry no
// image flags (positions are inside the box) and have a Velocities section.
#include "core/types.hpp"
#include "dem/domain.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace softsand::dem {

// Largest particle file read (about 40 million grains of CSV); larger files, directories and
// devices are refused with InputError naming the path.
inline constexpr std::uintmax_t kMaxParticleFileBytes = 4ull << 30;

class DemSystem;

struct ParticleRecord {
  Index id = 0;
  int type = 0;  // 0-based
  Vec3 x = Vec3::Zero();
  Real radius = 0;
  Real density = 0;  // 0: not given (CSV)
  Vec3 v = Vec3::Zero();
  Vec3 omega = Vec3::Zero();
};

std::vector<ParticleRecord> read_particles_csv(const std::string& path);
void write_particles_csv(const std::string& path, const DemSystem& s, bool velocities = true);

struct LiggghtsData {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  int atom_types = 1;
  std::vector<ParticleRecord> atoms;
};
LiggghtsData read_liggghts_data(const std::string& path);
void write_liggghts_data(const std::string& path, const DemSystem& s, const std::string& title = "softsand");

// Adds records to a system (InputError for a bad radius, a particle outside the domain, an
// unknown type, a density that differs from the type's material by more than 1e-6, or two
// grains at the same position, which no contact law can separate).
void add_particles(DemSystem& s, const std::vector<ParticleRecord>& records);

}  // namespace softsand::dem
