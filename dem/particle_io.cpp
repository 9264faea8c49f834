#include "dem/particle_io.hpp"

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "dem/dem_system.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace softsand::dem {

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream s(line);
  while (std::getline(s, cur, sep)) {
    const auto b = cur.find_first_not_of(" \t\r");
    const auto e = cur.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cur.substr(b, e - b + 1));
  }
  return out;
}

double to_num(const std::string& t, const std::string& path, std::size_t line) {
  try {
    std::size_t pos = 0;
    const double v = std::stod(t, &pos);
    if (pos != t.size()) throw std::invalid_argument(t);
    if (!std::isfinite(v)) throw InputError(path + ":" + std::to_string(line) + ": '" + t + "' is not finite");
    return v;
  } catch (const std::out_of_range&) {
    throw InputError(path + ":" + std::to_string(line) + ": '" + t + "' overflows or underflows a double");
  } catch (const std::invalid_argument&) {
    throw InputError(path + ":" + std::to_string(line) + ": '" + t + "' is not a number");
  }
}

// Refuses what cannot be a particle file before reading a byte of it (a directory, a device
// such as /dev/zero that never ends, a file above the documented limit).
std::ifstream open_in(const std::string& path) {
  if (const std::string why = input_file_problem(path, kMaxParticleFileBytes); !why.empty())
    throw InputError(path + ": cannot read the particle file: " + why);
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open the particle file");
  return f;
}

// Two grains whose centres are closer than half the smaller radius overlap by more than the
// smaller radius: beyond any watchdog limit, and with equal centres the contact normal is
// undefined. Refused with both grains named (a hash grid of cell size r_max / 2 finds them).
void refuse_coincident(const std::vector<ParticleRecord>& records) {
  double r_max = 0;
  for (const ParticleRecord& r : records) r_max = std::max(r_max, double(r.radius));
  if (records.size() < 2 || !(r_max > 0)) return;
  const double h = 0.5 * r_max;
  auto cell = [&](const Vec3& x, int a) { return static_cast<long long>(std::floor(x[a] / h)); };
  auto key = [](long long i, long long j, long long k) {
    return static_cast<std::uint64_t>(i) * 73856093ull ^ static_cast<std::uint64_t>(j) * 19349663ull ^
           static_cast<std::uint64_t>(k) * 83492791ull;
  };
  std::unordered_multimap<std::uint64_t, std::size_t> grid;
  grid.reserve(records.size());
  for (std::size_t n = 0; n < records.size(); ++n) {
    const ParticleRecord& p = records[n];
    const long long ci = cell(p.x, 0), cj = cell(p.x, 1), ck = cell(p.x, 2);
    for (long long di = -1; di <= 1; ++di)
      for (long long dj = -1; dj <= 1; ++dj)
        for (long long dk = -1; dk <= 1; ++dk) {
          auto [b, e] = grid.equal_range(key(ci + di, cj + dj, ck + dk));
          for (auto it = b; it != e; ++it) {
            const ParticleRecord& q = records[it->second];
            const double d = (p.x - q.x).norm();
            if (d < 0.5 * std::min(p.radius, q.radius)) {
              std::ostringstream m;
              m.precision(6);
              m << "dem: grains " << q.id << " and " << p.id << " are at (nearly) the same position: centres " << d
                << " m apart at (" << p.x.x() << ", " << p.x.y() << ", " << p.x.z()
                << "), less than half the smaller radius " << std::min(p.radius, q.radius)
                << " m (a duplicated line in the particle file?)";
              throw InputError(m.str());
            }
          }
        }
    grid.emplace(key(ci, cj, ck), n);
  }
}

std::ofstream open_out(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw IoError("cannot write " + path);
  f.precision(17);
  return f;
}

}  // namespace

std::vector<ParticleRecord> read_particles_csv(const std::string& path) {
  std::ifstream f = open_in(path);
  std::string line;
  std::size_t ln = 0;
  std::vector<std::string> header;
  while (std::getline(f, line)) {
    ++ln;
    if (line.empty() || line[0] == '#') continue;
    header = split(line, ',');
    break;
  }
  const std::vector<std::string> base{"id", "type", "x", "y", "z", "radius"};
  const bool has_v = header.size() == 9;
  if (header.size() < 6 || !std::equal(base.begin(), base.end(), header.begin()) ||
      (header.size() != 6 && !(has_v && header[6] == "vx" && header[7] == "vy" && header[8] == "vz")))
    throw InputError(path + ":" + std::to_string(ln) + ": expected the header id,type,x,y,z,radius[,vx,vy,vz]");
  std::vector<ParticleRecord> out;
  while (std::getline(f, line)) {
    ++ln;
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto t = split(line, ',');
    if (t.size() != header.size())
      throw InputError(path + ":" + std::to_string(ln) + ": expected " + std::to_string(header.size()) + " columns, got " +
                       std::to_string(t.size()));
    ParticleRecord r;
    r.id = static_cast<Index>(to_num(t[0], path, ln));
    r.type = static_cast<int>(to_num(t[1], path, ln));
    r.x = Vec3(to_num(t[2], path, ln), to_num(t[3], path, ln), to_num(t[4], path, ln));
    r.radius = to_num(t[5], path, ln);
    if (!(r.radius > 0))
      throw InputError(path + ":" + std::to_string(ln) + ": particle " + std::to_string(r.id) + " has radius " + t[5] +
                       "; the radius must be > 0");
    if (has_v) r.v = Vec3(to_num(t[6], path, ln), to_num(t[7], path, ln), to_num(t[8], path, ln));
    out.push_back(r);
  }
  return out;
}

void write_particles_csv(const std::string& path, const DemSystem& s, bool velocities) {
  std::ofstream f = open_out(path);
  const ParticleStore& p = s.particles();
  f << "id,type,x,y,z,radius" << (velocities ? ",vx,vy,vz" : "") << "\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    f << p.id[i] << "," << p.type[i] << "," << p.x[i].x() << "," << p.x[i].y() << "," << p.x[i].z() << "," << p.radius[i];
    if (velocities) f << "," << p.v[i].x() << "," << p.v[i].y() << "," << p.v[i].z();
    f << "\n";
  }
  if (!f) throw IoError("error writing " + path);
}

LiggghtsData read_liggghts_data(const std::string& path) {
  std::ifstream f = open_in(path);
  LiggghtsData d;
  std::string line;
  std::size_t ln = 1;
  std::getline(f, line);  // title
  long long natoms = -1;
  std::string section;
  std::vector<ParticleRecord> atoms;
  std::unordered_map<Index, std::size_t> by_id;
  auto strip = [](std::string s) {
    const auto h = s.find('#');
    if (h != std::string::npos) s = s.substr(0, h);
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return std::string();
    return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
  };
  while (std::getline(f, line)) {
    ++ln;
    const std::string t = strip(line);
    if (t.empty()) continue;
    std::istringstream ss(t);
    std::vector<std::string> w;
    for (std::string x; ss >> x;) w.push_back(x);
    if (w.size() == 1 && (w[0] == "Atoms" || w[0] == "Velocities" || w[0] == "Masses" || w[0] == "Pair" )) {
      section = w[0];
      continue;
    }
    if (section.empty()) {
      if (w.size() == 2 && w[1] == "atoms") natoms = static_cast<long long>(to_num(w[0], path, ln));
      else if (w.size() == 3 && w[1] == "atom" && w[2] == "types") d.atom_types = static_cast<int>(to_num(w[0], path, ln));
      else if (w.size() == 4 && w[2] == "xlo") { d.lo.x() = to_num(w[0], path, ln); d.hi.x() = to_num(w[1], path, ln); }
      else if (w.size() == 4 && w[2] == "ylo") { d.lo.y() = to_num(w[0], path, ln); d.hi.y() = to_num(w[1], path, ln); }
      else if (w.size() == 4 && w[2] == "zlo") { d.lo.z() = to_num(w[0], path, ln); d.hi.z() = to_num(w[1], path, ln); }
      // other header lines (e.g. xy xz yz) are ignored
      continue;
    }
    if (section == "Atoms") {
      if (w.size() != 7 && w.size() != 10)
        throw InputError(path + ":" + std::to_string(ln) +
                         ": an atom_style granular Atoms line has 7 or 10 values (id type diameter density x y z [ix iy iz])");
      ParticleRecord r;
      r.id = static_cast<Index>(to_num(w[0], path, ln)) - 1;  // LIGGGHTS ids start at 1
      r.type = static_cast<int>(to_num(w[1], path, ln)) - 1;
      r.radius = 0.5 * to_num(w[2], path, ln);
      r.density = to_num(w[3], path, ln);
      r.x = Vec3(to_num(w[4], path, ln), to_num(w[5], path, ln), to_num(w[6], path, ln));
      if (w.size() == 10) {
        const Vec3 L = d.hi - d.lo;
        for (int a = 0; a < 3; ++a) r.x[a] += to_num(w[7 + static_cast<std::size_t>(a)], path, ln) * L[a];
      }
      if (!(r.radius > 0))
        throw InputError(path + ":" + std::to_string(ln) + ": atom " + std::to_string(r.id) + " has diameter " + w[2] +
                         "; it must be > 0");
      by_id[r.id] = atoms.size();
      atoms.push_back(r);
    } else if (section == "Velocities") {
      if (w.size() != 7)
        throw InputError(path + ":" + std::to_string(ln) + ": a granular Velocities line has 7 values (id vx vy vz wx wy wz)");
      const Index id = static_cast<Index>(to_num(w[0], path, ln)) - 1;
      auto it = by_id.find(id);
      if (it == by_id.end()) throw InputError(path + ":" + std::to_string(ln) + ": velocity of unknown atom " + w[0]);
      atoms[it->second].v = Vec3(to_num(w[1], path, ln), to_num(w[2], path, ln), to_num(w[3], path, ln));
      atoms[it->second].omega = Vec3(to_num(w[4], path, ln), to_num(w[5], path, ln), to_num(w[6], path, ln));
    }
  }
  if (natoms >= 0 && static_cast<long long>(atoms.size()) != natoms)
    throw InputError(path + ": header says " + std::to_string(natoms) + " atoms, the Atoms section has " +
                     std::to_string(atoms.size()));
  d.atoms = std::move(atoms);
  return d;
}

void write_liggghts_data(const std::string& path, const DemSystem& s, const std::string& title) {
  std::ofstream f = open_out(path);
  const ParticleStore& p = s.particles();
  const Domain& dom = s.domain();
  f << "LIGGGHTS data file written by " << title << " (atom_style granular)\n\n";
  f << p.size() << " atoms\n" << s.materials().num_types() << " atom types\n\n";
  f << dom.lo.x() << " " << dom.hi.x() << " xlo xhi\n" << dom.lo.y() << " " << dom.hi.y() << " ylo yhi\n"
    << dom.lo.z() << " " << dom.hi.z() << " zlo zhi\n\nAtoms # granular\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Real density = s.materials().material(static_cast<std::size_t>(p.type[i])).density;
    // LIGGGHTS wants positions inside [lo, hi): wrap periodic axes.
    Vec3 x = p.x[i];
    for (int a = 0; a < 3; ++a)
      if (dom.periodic[a]) {
        const Real L = dom.hi[a] - dom.lo[a];
        x[a] -= L * std::floor((x[a] - dom.lo[a]) / L);
      }
    f << p.id[i] + 1 << " " << p.type[i] + 1 << " " << 2 * p.radius[i] << " " << density << " " << x.x() << " " << x.y()
      << " " << x.z() << "\n";
  }
  f << "\nVelocities\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    f << p.id[i] + 1 << " " << p.v[i].x() << " " << p.v[i].y() << " " << p.v[i].z() << " " << p.omega[i].x() << " "
      << p.omega[i].y() << " " << p.omega[i].z() << "\n";
  if (!f) throw IoError("error writing " + path);
}

void add_particles(DemSystem& s, const std::vector<ParticleRecord>& records) {
  refuse_coincident(records);
  for (const ParticleRecord& r : records) {
    if (r.type < 0 || static_cast<std::size_t>(r.type) >= s.materials().num_types())
      throw InputError("dem: particle " + std::to_string(r.id) + " has type " + std::to_string(r.type) +
                       " (0-based) but only " + std::to_string(s.materials().num_types()) + " material types exist");
    if (r.density > 0) {
      const Real md = s.materials().material(static_cast<std::size_t>(r.type)).density;
      if (std::abs(r.density - md) > 1e-6 * md)
        throw InputError("dem: particle " + std::to_string(r.id) + " has density " + std::to_string(r.density) +
                         " kg/m^3 but its material type has " + std::to_string(md));
    }
    s.add_particle(r.id, r.type, r.x, r.radius, r.v, r.omega);
  }
}

}  // namespace softsand::dem
