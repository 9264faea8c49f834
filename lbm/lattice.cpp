#include "lbm/lattice.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <map>
#include <utility>
#include <new>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "lbm/cell.hpp"

namespace softsand::lbm {

namespace {

constexpr Index kAlign = 8;  // doubles per 64-byte line

Index round_up(Index v, Index m) { return (v + m - 1) / m * m; }

std::string format_bytes(std::size_t b) {
  std::ostringstream s;
  s.precision(3);
  if (b >= (std::size_t(1) << 30)) s << double(b) / double(1ull << 30) << " GiB";
  else s << double(b) / double(1ull << 20) << " MiB";
  s << " (" << b << " bytes)";
  return s.str();
}

// z planes held by the array of direction q: the interior planes, and the ghost plane its
// populations stream into (c_z = -1: the bottom one, +1: the top one; see Lattice).
int array_z_lo(int q) { return cz[q] < 0 ? 0 : 1; }
int array_planes(int q, int nz) { return nz + (cz[q] != 0 ? 1 : 0); }

}  // namespace

const char* precision_name(Precision p) { return p == Precision::single_precision ? "single" : "double"; }

std::size_t memory_estimate(LatticeSize size, Precision precision, std::array<bool, 6> bounced) {
  const double px = std::ceil((size.nx + 2.0) / kAlign) * kAlign, py = size.ny + 2.0,
               pz = size.nz + 2.0;
  const double padded = px * py * pz;
  double planes = 1;  // the spare plane in front (Lattice::Lattice)
  for (int q = 0; q < Q; ++q) planes += array_planes(q, size.nz);
  const double populations = planes * px * py * double(storage_bytes_per_cell(precision) / Q);
  const double flags = padded * sizeof(Flag);
  const double runs = double(size.ny) * size.nz * sizeof(Run);
  // Boundary links: up to 5 per face cell on the box faces (interior solids add more;
  // they are counted when built, this is the allowance for the outer walls).
  const double face_cells[6] = {py * pz, py * pz, px * pz, px * pz, px * py, px * py};
  double faces = 0;
  for (int f = 0; f < 6; ++f) faces += bounced[std::size_t(f)] ? 0.0 : face_cells[f];
  // Per link: cell, direction, id (pressure and moving-wall links also keep their two
  // flux values, their neighbours and a share of a source row: a small part of the links).
  const double links = 5.0 * faces * (sizeof(Index) + 2);
  const double total = populations + flags + runs + links + 64.0 * sizeof(double);
  if (total > 1.8e19) return std::size_t(-1);
  return std::size_t(total);
}

Index padded_cells(LatticeSize size) {
  return round_up(Index(size.nx) + 2, kAlign) * (Index(size.ny) + 2) * (Index(size.nz) + 2);
}

std::size_t available_memory() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::size_t value = 0;
  std::string unit;
  while (in >> key >> value >> unit) {
    if (key == "MemAvailable:") return value * 1024;
  }
  return 0;
}

void Lattice::FreeDeleter::operator()(std::byte* p) const { std::free(p); }

Lattice::Lattice(LatticeSize size, LatticeOptions options)
    : size_(size), precision_(options.precision), bounce_back_in_kernel_(options.bounce_back_in_kernel) {
  if (size.nx <= 0 || size.ny <= 0 || size.nz <= 0) {
    std::ostringstream m;
    m << "lattice size " << size.nx << " x " << size.ny << " x " << size.nz
      << " is invalid: every dimension must be at least 1 cell";
    throw InputError(m.str());
  }
  const std::size_t need = memory_estimate(size, precision_);
  const std::size_t limit = options.memory_limit ? options.memory_limit : available_memory();
  if (limit != 0 && need > limit) {
    std::ostringstream m;
    m << "lattice " << size.nx << " x " << size.ny << " x " << size.nz << " (" << size.cells()
      << " cells) needs " << format_bytes(need) << " for a D3Q19 population set in "
      << precision_name(precision_) << " precision, but only " << format_bytes(limit)
      << " is available; use a coarser grid (memory scales with dx^-3) or a smaller domain";
    throw InputError(m.str());
  }
  // Rows padded to a multiple of 8 values and the arrays shifted by 7, so that every
  // interior row (x = 1) starts on a 64-byte line (in double; a 32-byte half line in
  // single): the stores and the 9 loads with c_x = 0 are aligned vector accesses. The
  // padding is the same in both precisions, so per-cell tables (coupling/) do not depend
  // on it.
  px_ = int(round_up(size.nx + 2, kAlign));
  py_ = size.ny + 2;
  pz_ = size.nz + 2;
  padded_ = Index(px_) * py_ * pz_;
  plane_ = Index(px_) * py_;  // a multiple of 8: every array starts on a line
  for (int i = 0; i < Q; ++i)
    offset_[i] = cx[i] + Index(px_) * (cy[i] + Index(py_) * cz[i]);
  // 2 MiB alignment and MADV_HUGEPAGE: the kernel streams 38 arrays at once, and with
  // 4 KiB pages the TLB misses of that many streams cost measurable bandwidth.
  constexpr std::size_t huge = std::size_t(2) << 20;
  // Array q holds only the z planes it is ever read or written at (array_z_lo, array_planes):
  // the ghost plane a population streams into across a z face, and no z ghost plane for the
  // 9 directions with c_z = 0 (nothing streams across z there): in a thin box (a Hele-Shaw
  // cell of 8 layers) the 2 ghost planes of 10 would otherwise be 15% of the lattice.
  // A spare plane in front keeps every a_[q] (which points to the array's padded index 0)
  // inside the allocation.
  Index total = plane_;
  for (int q = 0; q < Q; ++q) {
    z_lo_[std::size_t(q)] = array_z_lo(q);
    z_hi_[std::size_t(q)] = array_z_lo(q) + array_planes(q, size.nz) - 1;
    total += Index(array_planes(q, size.nz)) * plane_;
  }
  const std::size_t value_bytes = storage_bytes_per_cell(precision_) / Q;
  const std::size_t bytes = (std::size_t(total + kAlign) * value_bytes + huge - 1) / huge * huge;
  storage_.reset(static_cast<std::byte*>(std::aligned_alloc(huge, bytes)));
  if (!storage_) throw InputError("lattice allocation of " + format_bytes(need) + " failed (out of memory)");
  madvise(storage_.get(), bytes, MADV_HUGEPAGE);  // advice only: failure is harmless
  try {
    flags_.assign(std::size_t(padded_), fluid_flag);
  } catch (const std::bad_alloc&) {
    throw InputError("lattice allocation of " + format_bytes(need) + " failed (out of memory)");
  }
  static_assert(kAlignValues == kAlign);
  Index at = plane_;
  for (int q = 0; q < Q; ++q) {
    a_at_[std::size_t(q)] = at - Index(z_lo_[std::size_t(q)]) * plane_;
    at += Index(z_hi_[std::size_t(q)] - z_lo_[std::size_t(q)] + 1) * plane_;
  }
  bcs_.push_back({"fluid", BoundaryKind::no_slip, 1.0, {0, 0, 0}, false});
  bcs_.push_back({"solid", BoundaryKind::no_slip, 1.0, {0, 0, 0}, false});
  set_equilibrium(1.0, {0, 0, 0});
}

template <class S>
void Lattice::require_storage() const {
  const Precision p = std::is_same_v<S, float> ? Precision::single_precision : Precision::double_precision;
  if (p != precision_)
    throw std::logic_error(std::string("lattice populations stored in ") + precision_name(precision_) +
                           " precision read as " + precision_name(p) + " (use Lattice::with_storage)");
}

// post(q, y): "local" state A_{-q}(y), "shifted" state A_q(y + c_q).
template <class S>
SlotsOf<S> Lattice::post_collision() {
  require_storage<S>();
  SlotsOf<S> v;
  for (int q = 0; q < Q; ++q) {
    const auto u = std::size_t(q);
    v.base[u] = shifted_ ? array<S>(q) : array<S>(opposite(q));
    v.shift[u] = shifted_ ? offset_[q] : 0;
  }
  return v;
}

template <class S>
ConstSlotsOf<S> Lattice::post_collision() const {
  return const_cast<Lattice&>(*this).post_collision<S>();  // a read-only view of it
}

double Lattice::population(int q, Index n) const {
  return with_storage([&](auto tag) { return post_collision<typename decltype(tag)::type>()(q, n); });
}

void Lattice::set_population(int q, Index n, double v) {
  with_storage([&](auto tag) { post_collision<typename decltype(tag)::type>().set(q, n, v); });
}

// f_q(x) = post(q, x - c_q).
template <class S>
ConstSlotsOf<S> Lattice::step_input() const {
  ConstSlotsOf<S> v = post_collision<S>();
  for (int q = 0; q < Q; ++q) v.shift[std::size_t(q)] -= offset_[q];
  return v;
}

// The post-collision view of the other parity.
template <class S>
SlotsOf<S> Lattice::step_output() {
  shifted_ = !shifted_;
  const SlotsOf<S> v = post_collision<S>();
  shifted_ = !shifted_;
  return v;
}

template SlotsOf<double> Lattice::post_collision<double>();
template SlotsOf<float> Lattice::post_collision<float>();
template ConstSlotsOf<double> Lattice::post_collision<double>() const;
template ConstSlotsOf<float> Lattice::post_collision<float>() const;
template ConstSlotsOf<double> Lattice::step_input<double>() const;
template ConstSlotsOf<float> Lattice::step_input<float>() const;
template SlotsOf<double> Lattice::step_output<double>();
template SlotsOf<float> Lattice::step_output<float>();

std::array<int, 3> Lattice::coords(Index n) const {
  const int x = int(n % px_);
  const int y = int((n / px_) % py_);
  const int z = int(n / (Index(px_) * py_));
  return {x - 1, y - 1, z - 1};
}

Flag Lattice::add_boundary(const BoundaryCondition& bc) {
  if (bcs_.size() >= 255) throw InputError("more than 254 lattice boundary conditions");
  if ((bc.kind == BoundaryKind::pressure || bc.kind == BoundaryKind::pressure_abb) &&
      !(bc.rho > 0 && std::isfinite(bc.rho)))
    throw InputError("pressure boundary '" + bc.name + "': lattice density must be > 0");
  bcs_.push_back(bc);
  finalized_ = false;
  return Flag(bcs_.size() - 1);
}

void Lattice::set_boundary_density(Flag id, double rho) {
  if (id == 0 || id >= bcs_.size()) throw InputError("unknown lattice boundary id");
  if (!(rho > 0 && std::isfinite(rho)))
    throw InputError("boundary '" + bcs_[id].name + "': lattice density must be > 0");
  bcs_[id].rho = rho;
}

void Lattice::set_boundary_velocity(Flag id, std::array<double, 3> u) {
  if (id == 0 || id >= bcs_.size()) throw InputError("unknown lattice boundary id");
  bcs_[id].u = u;
}

void Lattice::set_face(Face face, Flag id) {
  if (id == 0 || id >= bcs_.size()) throw InputError("set_face: unknown boundary id");
  const int f = int(face);
  face_bc_[f] = id;
  periodic_[f / 2] = false;
  finalized_ = false;
}

void Lattice::set_periodic(int axis) {
  face_bc_[2 * axis] = face_bc_[2 * axis + 1] = 0;
  periodic_[axis] = true;
  finalized_ = false;
}

void Lattice::require_interior(int i, int j, int k) const {
  if (i < 0 || j < 0 || k < 0 || i >= size_.nx || j >= size_.ny || k >= size_.nz)
    throw InputError("lattice cell (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                     std::to_string(k) + ") is outside the lattice");
}

void Lattice::set_flag(int i, int j, int k, Flag id) {
  require_interior(i, j, k);
  if (id >= bcs_.size()) throw InputError("set_flag: unknown boundary id");
  flags_[index(i, j, k)] = id;
  finalized_ = false;
}

void Lattice::mark(Flag id, const std::function<bool(int, int, int)>& pred) {
  if (id >= bcs_.size()) throw InputError("mark: unknown boundary id");
  for (int k = 0; k < size_.nz; ++k)
    for (int j = 0; j < size_.ny; ++j)
      for (int i = 0; i < size_.nx; ++i)
        if (pred(i, j, k)) flags_[index(i, j, k)] = id;
  finalized_ = false;
}

// Ghost flags: faces with a condition first (z over y over x at shared edges), then the
// periodic images, axis by axis over the full padded range so edges and corners follow.
void Lattice::fill_periodic_flags() {
  const int n[3] = {size_.nx, size_.ny, size_.nz};
  const Index stride[3] = {1, px_, Index(px_) * py_};
  const int p[3] = {px_, py_, pz_};
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const Flag id = face_bc_[2 * a + side];
      if (periodic_[a] || id == 0) continue;
      const Index ghost = side == 0 ? 0 : n[a] + 1;
      for (int v = 0; v < p[c]; ++v)
        for (int u = 0; u < p[b]; ++u)
          flags_[ghost * stride[a] + u * stride[b] + v * stride[c]] = id;
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!periodic_[a]) continue;
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int v = 0; v < p[c]; ++v)
      for (int u = 0; u < p[b]; ++u) {
        const Index base = u * stride[b] + v * stride[c];
        flags_[base] = flags_[base + n[a] * stride[a]];
        flags_[base + (n[a] + 1) * stride[a]] = flags_[base + stride[a]];
      }
  }
}

// post(q, ghost) = post(q, image) for the directions that stream out of the ghost into
// the box. In the shifted state post(q, y) is the slot y + c_q: skipped where that leaves
// the padded box across another axis (no interior cell reads those).
void Lattice::fill_periodic_ghosts() {
  with_storage([&](auto tag) { fill_periodic_ghosts_as<typename decltype(tag)::type>(); });
}

template <class S>
void Lattice::fill_periodic_ghosts_as() {
  const SlotsOf<S> post = post_collision<S>();
  const int n[3] = {size_.nx, size_.ny, size_.nz};
  const Index stride[3] = {1, px_, Index(px_) * py_};
  const int p[3] = {px_, py_, pz_};
  const int* cv[3] = {cx, cy, cz};
  for (int a = 0; a < 3; ++a) {
    if (!periodic_[a]) continue;
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    int plus[5], minus[5], np = 0, nm = 0;
    for (int i = 0; i < Q; ++i) {
      if (cv[a][i] > 0) plus[np++] = i;
      if (cv[a][i] < 0) minus[nm++] = i;
    }
    const Index lo_src = n[a] * stride[a], hi_dst = (n[a] + 1) * stride[a];
    // The slot post(q, y) at y (coordinate u along b, v along c) also has to lie in a z plane
    // its array holds (the ghost planes of the z faces are held only where read, see the
    // constructor); on the x and y faces the z ghost planes are otherwise skipped.
    const auto inside = [&](int q, int u, int v) {
      const int ub = u + cv[b][q], vc = v + cv[c][q];
      if (!(ub >= 0 && ub < p[b] && vc >= 0 && vc < p[c])) return false;
      if (a == 2) return true;  // z faces: the directions with c_z != 0, on their own planes
      const int z = a == 0 ? v : u;
      return shifted_ ? holds_plane(q, z + cz[q]) : holds_plane(opposite(q), z);
    };
    parallel_for(
        std::size_t(p[c]),
        [&](std::size_t vs) {
          const int v = int(vs);
          for (int u = 0; u < p[b]; ++u) {
            const Index base = u * stride[b] + Index(v) * stride[c];
            if (a == 0 && u + 4 < p[b])  // x faces: one miss per slot (stream_collide.hpp)
              for (int q = 0; q < 5; ++q) {
                const Index ahead = base + 4 * stride[b];
                if (inside(plus[q], u + 4, v)) {
                  __builtin_prefetch(&post.slot(plus[q], ahead + lo_src));
                  __builtin_prefetch(&post.slot(plus[q], ahead), 1);
                }
                if (inside(minus[q], u + 4, v)) {
                  __builtin_prefetch(&post.slot(minus[q], ahead + stride[a]));
                  __builtin_prefetch(&post.slot(minus[q], ahead + hi_dst), 1);
                }
              }
            for (int q = 0; q < 5; ++q) {
              // Raw copies: the same bits in either storage.
              if (inside(plus[q], u, v)) post.slot(plus[q], base) = post.slot(plus[q], base + lo_src);
              if (inside(minus[q], u, v))
                post.slot(minus[q], base + hi_dst) = post.slot(minus[q], base + stride[a]);
            }
          }
        },
        8);
  }
}

void Lattice::finalize() {
  fill_periodic_flags();
  runs_.clear();
  wall_links_ = {};
  pressure_links_ = {};
  sources_ = {};
  fluid_cells_ = 0;
  std::vector<std::size_t> links_per_bc(bcs_.size(), 0);
  const auto resting_wall = [&](Flag s) { return s != fluid_flag && bcs_[s].kind == BoundaryKind::no_slip; };
  const auto add_run = [&](Index begin, Index end) {
    Run run{begin, end, 0};
    if (bounce_back_in_kernel_)
      for (int q = 1; q < Q; ++q) {
        bool all = true;
        for (Index n = begin; n < end && all; ++n) all = resting_wall(flags_[n - offset_[q]]);
        if (all) run.bounce |= std::uint32_t(1) << q;
      }
    runs_.push_back(run);
  };
  for (int k = 0; k < size_.nz; ++k)
    for (int j = 0; j < size_.ny; ++j) {
      // The row's runs first (their bounce masks decide which links are needed), then the
      // links of their cells in the same order as before.
      const std::size_t first_run = runs_.size();
      Index start = -1;
      for (int i = 0; i <= size_.nx; ++i) {
        const bool is_fluid = i < size_.nx && flags_[index(i, j, k)] == fluid_flag;
        if (is_fluid && start < 0) start = index(i, j, k);
        if (!is_fluid && start >= 0) {
          add_run(start, index(i - 1, j, k) + 1);
          start = -1;
        }
      }
      for (std::size_t r = first_run; r < runs_.size(); ++r)
        for (Index n = runs_[r].begin; n < runs_[r].end; ++n) {
          ++fluid_cells_;
          for (int q = 1; q < Q; ++q) {
            const Flag s = flags_[n - offset_[q]];
            if (s == fluid_flag || (runs_[r].bounce >> q & 1u)) continue;
            LinkList& list = (bcs_[s].kind == BoundaryKind::pressure || bcs_[s].kind == BoundaryKind::pressure_abb)
                                 ? pressure_links_
                                 : wall_links_;
            list.cell.push_back(n);
            list.dir.push_back(std::uint8_t(q));
            list.bc.push_back(s);
            if (&list == &pressure_links_) {
              // The ghost's own fluid neighbour: one axis step from the ghost along c_q.
              const Index ghost = n - offset_[q];
              const int c[3] = {cx[q], cy[q], cz[q]};
              const Index step[3] = {1, px_, Index(px_) * py_};
              const auto is_fluid = [&](Index cand) {
                const auto cc = coords(cand);
                return cc[0] >= 0 && cc[1] >= 0 && cc[2] >= 0 && cc[0] < size_.nx &&
                       cc[1] < size_.ny && cc[2] < size_.nz && flags_[cand] == fluid_flag;
              };
              Index m = n, e = 0;
              for (int a = 0; a < 3 && e == 0; ++a) {
                if (c[a] == 0) continue;
                const Index cand = ghost + c[a] * step[a];
                if (is_fluid(cand)) {
                  m = cand;
                  e = c[a] * step[a];
                }
              }
              list.next.push_back(m);
              list.next2.push_back(e != 0 && is_fluid(m + e) ? m + e : -1);
            }
            ++links_per_bc[s];
          }
        }
    }
  if (fluid_cells_ == 0) throw InputError("the lattice has no fluid cell");
  // Pressure sources: the distinct (m, m2) of the non-equilibrium-extrapolation links, in
  // the order of first use (deterministic).
  std::map<std::pair<Index, Index>, std::int32_t> row;
  LinkList& pl = pressure_links_;
  pl.source.assign(pl.size(), -1);
  for (std::size_t l = 0; l < pl.size(); ++l) {
    const BoundaryCondition& bc = bcs_[pl.bc[l]];
    if (bc.kind != BoundaryKind::pressure) continue;
    const auto [it, added] = row.try_emplace({pl.next[l], pl.next2[l]}, std::int32_t(sources_.size()));
    if (added) {
      sources_.m.push_back(pl.next[l]);
      sources_.m2.push_back(pl.next2[l]);
      sources_.extrapolate.push_back(0);
    }
    if (bc.extrapolate_velocity) sources_.extrapolate[std::size_t(it->second)] = 1;
    pl.source[l] = it->second;
  }
  sources_.state.assign(sources_.size() * PressureSources::width, 0.0);
  bool moving = false;
  for (const Flag id : wall_links_.bc) moving = moving || bcs_[id].kind == BoundaryKind::moving_wall;
  for (LinkList* list : {&wall_links_, &pressure_links_}) {
    const std::size_t n = (list == &pressure_links_ || moving) ? list->size() : 0;
    list->in.assign(n, 0.0);
    list->out.assign(n, 0.0);
  }
  for (std::size_t id = 2; id < bcs_.size(); ++id) {
    if (bcs_[id].kind == BoundaryKind::no_slip || links_per_bc[id] > 0) continue;
    throw InputError("lattice boundary '" + bcs_[id].name +
                     "' has no boundary link: the cells or faces it was given touch no fluid"
                     " cell (check its region against the lattice and the solid cells)");
  }
  finalized_ = true;
}

void Lattice::set_equilibrium(const std::function<double(int, int, int)>& rho,
                              const std::function<std::array<double, 3>(int, int, int)>& u) {
  for (int k = -1; k <= size_.nz; ++k)
    for (int j = -1; j <= size_.ny; ++j)
      for (int i = -1; i <= size_.nx; ++i) {
        const int ic = std::clamp(i, 0, size_.nx - 1), jc = std::clamp(j, 0, size_.ny - 1),
                  kc = std::clamp(k, 0, size_.nz - 1);
        const auto v = u(ic, jc, kc);
        double feq[Q];
        equilibrium(rho(ic, jc, kc), v[0], v[1], v[2], feq);
        const Index n = index(i, j, k);
        with_storage([&](auto tag) {
          using S = typename decltype(tag)::type;
          for (int q = 0; q < Q; ++q)
            if (holds_plane(opposite(q), k + 1)) array<S>(opposite(q))[n] = PopulationCodec<S>::encode(feq[q], q);
        });
      }
  shifted_ = false;  // written in the local state's layout
}

void Lattice::set_equilibrium(double rho, std::array<double, 3> u) {
  double feq[Q];
  equilibrium(rho, u[0], u[1], u[2], feq);
  with_storage([&](auto tag) {
    using S = typename decltype(tag)::type;
    for (int q = 0; q < Q; ++q) {
      const int o = opposite(q);
      const std::size_t a = std::size_t(o);
      std::fill(array<S>(o) + Index(z_lo_[a]) * plane_, array<S>(o) + Index(z_hi_[a] + 1) * plane_,
                PopulationCodec<S>::encode(feq[q], q));
    }
  });
  shifted_ = false;
}

std::vector<double> Lattice::save_populations() const {
  std::vector<double> out(population_values());
  save_populations(0, out);
  return out;
}

void Lattice::load_populations(const std::vector<double>& flat) {
  if (flat.size() != population_values())
    throw InputError("lattice checkpoint has " + std::to_string(flat.size()) + " populations, expected " +
                     std::to_string(population_values()));
  load_populations(0, flat);
}

// The flat layout: q, then k, j, i (x fastest); visit(at, q, n, len) for each piece of a row
// of interior cells n.. n + len - 1 that holds the values [at, at + len).
namespace {
template <class Visit>
void for_flat_range(const Lattice& lat, std::size_t begin, std::size_t count, const Visit& visit) {
  const auto& s = lat.size();
  const std::size_t nx = std::size_t(s.nx), row_values = nx, cells = std::size_t(s.cells());
  std::size_t at = begin;
  const std::size_t end = begin + count;
  while (at < end) {
    const std::size_t q = at / cells, rest = at % cells;
    const std::size_t row = rest / row_values, i = rest % row_values;
    const int j = int(row % std::size_t(s.ny)), k = int(row / std::size_t(s.ny));
    const std::size_t len = std::min(nx - i, end - at);
    visit(at - begin, int(q), lat.index(int(i), j, k), len);
    at += len;
  }
}
}  // namespace

void Lattice::save_populations(std::size_t begin, std::span<double> out) const {
  if (begin + out.size() > population_values()) throw InputError("lattice: population slab out of range");
  with_storage([&](auto tag) {
    using S = typename decltype(tag)::type;
    const ConstSlotsOf<S> post = post_collision<S>();
    for_flat_range(*this, begin, out.size(), [&](std::size_t o, int q, Index n, std::size_t len) {
      const S rest = PopulationCodec<S>::encode(w[q], q);
      for (std::size_t l = 0; l < len; ++l) {
        const Index m = n + Index(l);
        out[o + l] = double(flags_[std::size_t(m)] == fluid_flag ? post.slot(q, m) : rest);
      }
    });
  });
}

void Lattice::load_populations(std::size_t begin, std::span<const double> in) {
  if (begin + in.size() > population_values()) throw InputError("lattice: population slab out of range");
  shifted_ = false;  // restored in the local state's layout: the same bits either way
  with_storage([&](auto tag) {
    using S = typename decltype(tag)::type;
    for_flat_range(*this, begin, in.size(), [&](std::size_t o, int q, Index n, std::size_t len) {
      S* a = array<S>(opposite(q)) + n;
      for (std::size_t l = 0; l < len; ++l) a[l] = S(in[o + l]);  // exact: values of S widened
    });
  });
}

}  // namespace softsand::lbm
