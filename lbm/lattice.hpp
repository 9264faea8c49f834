#pragma once
// The D3Q19 lattice: populations, cell flags, boundary conditions and the lists the
// stream-collide kernel runs over.
//
// Storage: structure of arrays, one contiguous array A_q per direction q (doubles, or in
// single precision floats of f_q - w_q: PopulationCodec below), over
// a box padded by one ghost layer on every side (linear index n = x + px*(y + py*z), x in
// [0, nx+1], interior x in [1, nx]; px is nx + 2 rounded up to 8 so that interior rows
// start on a cache line). ONE such set: streaming is in place, in the AA pattern (Bailey
// et al. 2009), two kernels that alternate and between them keep every cell's 19 slots
// to itself:
//   state "local"   f*_q(y) (post-collision) in A_{-q}(y)        (after a local step)
//   state "shifted" f*_q(y) in A_q(y + c_q)                       (after a shifted step)
//   local step   (from "shifted"): reads f_q(x) = A_q(x), writes f*_q(x) to A_{-q}(x)
//   shifted step (from "local"):   reads f_q(x) = A_{-q}(x - c_q), writes A_q(x + c_q)
// Each slot a cell reads is a slot it writes and no other cell touches, so a step is
// race-free in place and the same bits for any thread count. In both states the step
// input is f_q(x) = post(q, x - c_q) where post(q, y) is the slot of f*_q(y)
// (post_collision()): the kernels, the boundaries and the periodic copies are written
// once against these slot views (PopulationSlots), not per parity.
//
// Boundaries are links: a fluid cell x whose neighbour s = x - c_i is not fluid (a solid,
// wall, inlet or outlet cell, in the interior or in the ghost layer) gets, before each
// step, post(i, s) set to the population that the boundary returns to x. Each such slot
// is read by exactly one fluid cell, so this is exact and leaves the kernel free of
// branches:
//   no_slip / moving wall (half-way bounce-back, Ladd 1994; a velocity inlet is a moving
//   wall): f_i(x) = f*_{-i}(x) + 6 w_i rho(x) c_i . u_w
//   pressure_abb (anti-bounce-back, Ginzburg 2008; Krueger et al. 2017 eq. 5.53):
//   f_i(x) = -f*_{-i}(x) + rho_w E_i,   E_i = 2 w_i [1 + 9/2 (c_i.u)^2 - 3/2 u^2], u = u(x)
//   This fixes f_i + f_{-i} = 2 f_i^eq,+(rho_w) on the link, but the even non-equilibrium
//   2 (1 - 1/tau) f_i^neq,+ (shear stress on diagonal links) is missing from that sum, so
//   the imposed pressure is off by a viscous amount: +5% in the pressure gradient of a
//   Poiseuille channel at tau = 0.9, independent of resolution (tests/lbm).
//   pressure (the default): non-equilibrium extrapolation (Guo, Zheng & Shi 2002, Chin.
//   Phys. 11 366) on the ghost s = x - c_i: s takes the post-collision non-equilibrium of
//   its own fluid neighbour m (s plus one axis step e of c_i: m = x for a face-normal
//   link, the tangentially shifted cell for a diagonal one), the density
//   rho_s = 2 rho_w - rho(m) (rho_w at the midpoint between s and m) and the velocity
//   u_s: u(m) with its component along e extrapolated, 2 u_e(m) - u_e(m + e) (zero
//   gradient if m + e is not fluid or extrapolate_velocity is off):
//   f_i(x) = f*_i(m) + f_i^eq(rho_s, u_s) - f_i^eq(rho(m), u(m)).
//   Exact for fully developed channel flow; the velocity extrapolation carries the
//   normal strain of diverging flows (a radial inlet) that a zero gradient would lose.
// The wall or pressure sits half-way along the link. Periodic faces are ghost copies.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "core/types.hpp"
#include "lbm/d3q19.hpp"

namespace softsand::lbm {

enum class BoundaryKind : std::uint8_t {
  no_slip,      // half-way bounce-back at rest
  moving_wall,  // half-way bounce-back with wall velocity u (also: velocity inlet)
  pressure,     // density rho (p = (rho - 1)/3 lattice) half-way on the link, with the
                // non-equilibrium of the boundary cell carried over (see below)
  pressure_abb, // plain anti-bounce-back at density rho (viscous error, see below)
};

struct BoundaryCondition {
  std::string name;                 // for messages ("inlet", "outer perimeter")
  BoundaryKind kind = BoundaryKind::no_slip;
  double rho = 1.0;                 // pressure: lattice density at the boundary
  std::array<double, 3> u{0, 0, 0}; // moving_wall: wall velocity; pressure: unused
  // pressure: extrapolate the ghost velocity linearly (accurate for diverging flow, e.g.
  // a radial inlet) or copy it (zero gradient: more robust; needed for stability at
  // tau -> 1/2 in tests/lbm, see the Hele-Shaw cases).
  bool extrapolate_velocity = true;
};

enum class Face { x_min, x_max, y_min, y_max, z_min, z_max };

// Flag of a cell: 0 fluid, otherwise the id of its boundary condition.
using Flag = std::uint8_t;
inline constexpr Flag fluid_flag = 0;
inline constexpr Flag solid_flag = 1;  // id of the built-in no-slip condition "solid"

// How populations are stored (fluid.precision). Arithmetic is in double either way; single
// precision halves the storage and the bytes a cell update moves.
enum class Precision : std::uint8_t { double_precision, single_precision };
const char* precision_name(Precision p);  // "double", "single"

// Bytes of population storage per padded cell (Q stored values: one set; the z ghost planes
// are held only by the directions that stream into them, see Lattice's constructor).
constexpr std::size_t storage_bytes_per_cell(Precision p) {
  return std::size_t(Q) * (p == Precision::single_precision ? sizeof(float) : sizeof(double));
}

struct LatticeSize {
  int nx = 0, ny = 0, nz = 0;
  Index cells() const { return Index(nx) * ny * nz; }
};

// Bytes the lattice will allocate (one population set over the padded box, flags, and
// an allowance for link and run lists), computed before any allocation. bounced: the faces
// (Face order) known to be resting no-slip walls, which the kernel bounces back without
// links (Run::bounce); unknown faces are allowed their links.
std::size_t memory_estimate(LatticeSize size, Precision precision = Precision::double_precision,
                            std::array<bool, 6> bounced = {});
// Cells of the padded box (ghost layer, rows rounded up to 8): the length of per-cell arrays
// indexed by the padded linear index (the coupling's tables).
Index padded_cells(LatticeSize size);
// Memory the system says is available (MemAvailable), or 0 if unknown.
std::size_t available_memory();

struct LatticeOptions {
  // Refuse lattices whose memory_estimate exceeds this; 0 means the available memory.
  std::size_t memory_limit = 0;
  Precision precision = Precision::double_precision;
  // Resting no-slip faces met by a whole run are bounced back by the stream-collide kernel
  // itself (Run::bounce), without links; false keeps a link for every one (the reference
  // the tests compare the kernel's bounce-back with).
  bool bounce_back_in_kernel = true;
};

// A run of consecutive fluid cells [begin, end) along x (padded linear indices).
struct Run {
  Index begin, end;
  // Directions q (bit q) that the kernel bounces back for every cell x of the run: each
  // x - c_q is a resting no-slip cell (a plate of a Hele-Shaw cell, a solid block's face),
  // so f_q(x) = f*_{-q}(x) is read straight from x's own slot post(-q, x), which no other
  // cell reads or writes in the step (lattice.hpp's AA pattern), and these links are not
  // in the wall list. The same bits as the link (no arithmetic on the value), a pass over
  // 2.6 million links less in heleshaw_paper.
  std::uint32_t bounce = 0;
};

// Boundary links of one kind, structure of arrays.
struct LinkList {
  std::vector<Index> cell;         // fluid cell x (padded index)
  std::vector<std::uint8_t> dir;   // direction i pulled from x - c_i
  std::vector<Flag> bc;            // boundary id
  std::vector<Index> next;         // pressure links: the fluid neighbour m of the ghost
  std::vector<Index> next2;        // pressure links: m + (m - ghost) if fluid, else -1
  std::vector<std::int32_t> source;  // pressure links: row in PressureSources, -1 for abb
  // Written by the boundary pass of each step (lbm/flux.hpp): the population the
  // boundary returned to x (f_i(x), mass in) and the one x streamed into the boundary
  // (f*_{-i}(x), mass out). Empty for a wall list without moving walls: a resting
  // bounce-back link returns what it received (no flux), and the plates of a Hele-Shaw
  // cell have millions of links.
  std::vector<double> in, out;
  std::size_t size() const { return cell.size(); }
};

// The distinct (m, m2) cells of the pressure links (one per boundary cell on a flat face,
// a few more at edges): their density, velocity and non-equilibrium stress are computed
// once per step and shared by the ~5 links that use them.
struct PressureSources {
  std::vector<Index> m, m2;         // as LinkList::next / next2
  std::vector<std::uint8_t> extrapolate;  // some link of this source extrapolates u
  std::vector<double> state;        // per source: rho, u(3), v(3), Pi^neq (xx yy zz xy xz yz)
  static constexpr int width = 13;
  std::size_t size() const { return m.size(); }
};

// The stored value of population f_q. Double: f_q itself. Single: the float of the deviation
// f_q - w_q from the rest weight: near rest f_q = w_q (1 + O(Ma)), and a float of f_q itself
// would spend its 24 bits on w_q and keep ~1e-8 of absolute resolution; the deviation keeps
// 24 bits of what the flow carries (round-off 6e-8 relative to the deviation, not to w_q).
template <class S>
struct PopulationCodec;
template <>
struct PopulationCodec<double> {
  [[gnu::always_inline]] static double decode(double s, int) { return s; }
  [[gnu::always_inline]] static double encode(double f, int) { return f; }
};
template <>
struct PopulationCodec<float> {
  [[gnu::always_inline]] static double decode(float s, int q) { return w[q] + double(s); }
  [[gnu::always_inline]] static float encode(double f, int q) { return float(f - w[q]); }
};

// Where population q of padded cell n lives in the single array set:
// base[q][n + shift[q]]. Views of the same storage for the current post-collision state
// and for the input and output of the next step (see the top of this file). T is the
// stored type (double or float, const for a read-only view); operator() and set() decode
// and encode (PopulationCodec), slot() is the raw storage (for copies and prefetches).
template <class T>
struct PopulationSlots {
  using Stored = std::remove_const_t<T>;
  using Codec = PopulationCodec<Stored>;
  std::array<T*, Q> base{};
  std::array<Index, Q> shift{};
  T& slot(int q, Index n) const { return base[std::size_t(q)][n + shift[std::size_t(q)]]; }
  double operator()(int q, Index n) const { return Codec::decode(slot(q, n), q); }
  void set(int q, Index n, double f) const
    requires(!std::is_const_v<T>)
  {
    slot(q, n) = Codec::encode(f, q);
  }
  // A writable view reads as a read-only one.
  operator PopulationSlots<const T>() const
    requires(!std::is_const_v<T>)
  {
    PopulationSlots<const T> v;
    for (std::size_t q = 0; q < std::size_t(Q); ++q) {
      v.base[q] = base[q];
      v.shift[q] = shift[q];
    }
    return v;
  }
};
template <class S>
using SlotsOf = PopulationSlots<S>;
template <class S>
using ConstSlotsOf = PopulationSlots<const S>;
using Slots = SlotsOf<double>;
using ConstSlots = ConstSlotsOf<double>;

// The stored type of a precision, as a tag for Lattice::with_storage's visitor.
template <class S>
struct StorageTag {
  using type = S;
};

class Lattice {
 public:
  // Throws InputError for a non-positive size or when memory_estimate(size) exceeds the
  // limit (the message gives both in bytes), before allocating anything.
  explicit Lattice(LatticeSize size, LatticeOptions options = {});

  const LatticeSize& size() const { return size_; }
  int px() const { return px_; }
  int py() const { return py_; }
  int pz() const { return pz_; }
  Index padded_cells() const { return padded_; }
  // Padded linear index of interior cell (i, j, k), 0-based: i in [0, nx).
  Index index(int i, int j, int k) const {
    return Index(i + 1) + Index(px_) * (Index(j + 1) + Index(py_) * Index(k + 1));
  }
  // Interior coordinates of a padded index (may be -1 or n for ghost cells).
  std::array<int, 3> coords(Index n) const;
  Index offset(int i) const { return offset_[i]; }  // n(x + c_i) - n(x)

  // --- geometry and boundary conditions (call before the first step, or call
  // --- finalize() again after changes)
  // Adds a condition and returns its id (1..254). Id 1 is the built-in no-slip "solid".
  Flag add_boundary(const BoundaryCondition& bc);
  const BoundaryCondition& boundary(Flag id) const { return bcs_.at(id); }
  int boundary_count() const { return int(bcs_.size()) - 1; }
  // Changes the value of a condition during a run (e.g. a pressure ramp); no re-finalize.
  void set_boundary_density(Flag id, double rho);
  void set_boundary_velocity(Flag id, std::array<double, 3> u);

  // Faces are periodic by default. set_face makes the ghost layer of a face the
  // condition id; an axis is periodic only if both of its faces are.
  void set_face(Face face, Flag id);
  void set_periodic(int axis);
  bool periodic(int axis) const { return periodic_[axis]; }
  // Marks interior cell (i, j, k) (or every cell where pred(i, j, k) holds) with id.
  void set_flag(int i, int j, int k, Flag id);
  void mark(Flag id, const std::function<bool(int, int, int)>& pred);
  Flag flag(int i, int j, int k) const { return flags_[index(i, j, k)]; }
  Flag flag_at(Index n) const { return flags_[n]; }

  // Builds the fluid runs and boundary links. Throws InputError if a pressure or
  // moving-wall condition ends up with no link (it touches no fluid cell), or if there is
  // no fluid cell at all.
  void finalize();
  bool finalized() const { return finalized_; }

  // --- populations
  // Sets every cell (fluid or not) to the equilibrium of rho(i,j,k), u(i,j,k).
  void set_equilibrium(const std::function<double(int, int, int)>& rho,
                       const std::function<std::array<double, 3>(int, int, int)>& u);
  void set_equilibrium(double rho, std::array<double, 3> u);
  // How the populations are stored (LatticeOptions::precision).
  Precision precision() const { return precision_; }
  // Calls f(StorageTag<S>{}) with S the stored type (double or float): code that reads or
  // writes populations is instantiated for both storages and chosen once per call here,
  // never per cell.
  template <class F>
  decltype(auto) with_storage(F&& f) const {
    if (precision_ == Precision::single_precision) return f(StorageTag<float>{});
    return f(StorageTag<double>{});
  }
  // Post-collision populations f*_q(n) of the current state (at a non-fluid cell: what
  // its boundary links hold, or stale values), as views of stored type S (std::logic_error
  // if S is not the lattice's: read through with_storage).
  template <class S = double>
  ConstSlotsOf<S> post_collision() const;
  template <class S = double>
  SlotsOf<S> post_collision();
  double population(int q, Index n) const;
  void set_population(int q, Index n, double v);
  // Where the next step reads f_q(n) = post(q, n - c_q) and where it writes f*_q(n).
  template <class S = double>
  ConstSlotsOf<S> step_input() const;
  template <class S = double>
  SlotsOf<S> step_output();
  // After a step's kernel: its output becomes the current state (flips the parity).
  void advance() { shifted_ = !shifted_; }
  // true: the next step is the local one (the state is "shifted").
  bool shifted() const { return shifted_; }

  // Checkpoint: interior cells only, layout [i][k][j][x] (x fastest), Q * cells values,
  // the stored post-collision populations whatever the parity, widened to double: f*_q in
  // double precision, the deviation f*_q - w_q in single (exact in both directions, so a
  // restart continues bit for bit; a checkpoint of one precision is meaningless in the
  // other: its owner records the precision and refuses a mismatch). Non-fluid cells hold
  // the rest state (w_i; 0 in single), as nothing reads them. Both kernels do the same
  // arithmetic, so a restored state continues bitwise identically in either parity.
  std::vector<double> save_populations() const;
  void load_populations(const std::vector<double>& flat);  // InputError on wrong size
  // The same in slabs (checkpoints write and read them without a whole copy): values
  // [begin, begin + out.size()) of the flat array of population_values() values. A load
  // in slabs must cover the whole array (every slab once, any order) before the next step.
  std::size_t population_values() const { return std::size_t(Q) * std::size_t(size_.cells()); }
  void save_populations(std::size_t begin, std::span<double> out) const;
  void load_populations(std::size_t begin, std::span<const double> in);

  // --- lists for the kernels
  const std::vector<Run>& runs() const { return runs_; }
  const LinkList& wall_links() const { return wall_links_; }      // no_slip, moving_wall
  const LinkList& pressure_links() const { return pressure_links_; }
  LinkList& wall_links() { return wall_links_; }
  LinkList& pressure_links() { return pressure_links_; }
  PressureSources& pressure_sources() { return sources_; }
  Index fluid_cells() const { return fluid_cells_; }

  // Refills the ghost copies of periodic faces in the current post-collision populations.
  void fill_periodic_ghosts();

 private:
  template <class S>
  void fill_periodic_ghosts_as();
  template <class S>
  void require_storage() const;
  // A_q of stored type S, at padded index 0 (valid for z_lo_..z_hi_ only).
  template <class S>
  S* array(int q) const {
    return reinterpret_cast<S*>(storage_.get()) + (kAlignValues - 1) + a_at_[std::size_t(q)];
  }
  static constexpr Index kAlignValues = 8;  // rows are padded to this many values
  void fill_periodic_flags();
  void require_interior(int i, int j, int k) const;

  LatticeSize size_;
  int px_, py_, pz_;
  Index padded_;
  Index offset_[Q];
  struct FreeDeleter {
    void operator()(std::byte* p) const;
  };
  Precision precision_ = Precision::double_precision;
  bool bounce_back_in_kernel_ = true;
  std::unique_ptr<std::byte[], FreeDeleter> storage_;  // the Q arrays, 2 MiB aligned
  Index plane_;                         // cells of a z plane of the padded box
  std::array<int, Q> z_lo_{}, z_hi_{};  // z planes (padded) held by A_q (see the constructor)
  std::array<Index, Q> a_at_{};         // A_q's padded index 0, in values from the first row
  bool holds_plane(int array, int z) const {
    return z >= z_lo_[std::size_t(array)] && z <= z_hi_[std::size_t(array)];
  }
  bool shifted_ = false;                // parity of the stored state (see the top)
  std::vector<Flag> flags_;
  std::vector<BoundaryCondition> bcs_;  // index = id; [0] is a placeholder for fluid
  std::array<Flag, 6> face_bc_{};       // 0 = periodic
  std::array<bool, 3> periodic_{true, true, true};
  bool finalized_ = false;
  std::vector<Run> runs_;
  LinkList wall_links_, pressure_links_;
  PressureSources sources_;
  Index fluid_cells_ = 0;
};

}  // namespace softsand::lbm
