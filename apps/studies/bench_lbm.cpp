#include "apps/studies/bench_lbm.hpp"

#include <sys/mman.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <sstream>

#include "core/parallel.hpp"
#include "lbm/collision_table.hpp"
#include "lbm/stream_collide.hpp"

namespace softsand::lbm {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct FreeDelete {
  void operator()(double* p) const { std::free(p); }
};

// 2 MiB aligned, MADV_HUGEPAGE: the same page size as the lattice, so that the triad and
// the kernel see the same TLB behaviour.
std::unique_ptr<double[], FreeDelete> huge_array(std::size_t n) {
  const std::size_t huge = std::size_t(2) << 20;
  const std::size_t bytes = (n * sizeof(double) + huge - 1) / huge * huge;
  auto* p = static_cast<double*>(std::aligned_alloc(huge, bytes));
  if (!p) throw std::bad_alloc();
  madvise(p, bytes, MADV_HUGEPAGE);
  return std::unique_ptr<double[], FreeDelete>(p);
}

// a = b + s c over 2^25 doubles per array (3 x 256 MiB, far beyond the caches), in
// chunks of 64 Ki elements through the core parallel wrapper. Returns STREAM GB/s (24 B
// per element), best of `passes` after one warm-up pass.
double triad_gbs(int passes) {
  const std::size_t n = std::size_t(1) << 25, chunk = std::size_t(1) << 16;
  static auto a = huge_array(n), b = huge_array(n), c = huge_array(n);
  static bool filled = false;
  if (!filled) {
    parallel_for_chunks(n, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo; i < hi; ++i) {
        a[i] = 0.0;
        b[i] = 1.0;
        c[i] = 2.0;
      }
    }, chunk);
    filled = true;
  }
  double best = 1e300;
  const double s = 3.0;
  for (int r = 0; r < passes + 1; ++r) {
    const auto t0 = Clock::now();
    double* pa = a.get();
    const double* pb = b.get();
    const double* pc = c.get();
    parallel_for_chunks(n, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo; i < hi; ++i) pa[i] = pb[i] + s * pc[i];
    }, chunk);
    const double t = seconds_since(t0);
    if (r > 0) best = std::min(best, t);  // the first pass is a warm-up
  }
  return 24.0 * double(n) / best * 1e-9;
}

template <class Op>
double time_operator(Lattice& lat, const Op& op, int steps, int repeats) {
  step(lat, op, NoForce{});  // warm-up (also finalizes)
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    for (int s = 0; s < steps; ++s) step(lat, op, NoForce{});
    best = std::min(best, seconds_since(t0));
  }
  return double(lat.size().cells()) * steps / best * 1e-6;
}

}  // namespace

LbmBenchResult bench_lbm(int threads, int n, int steps, int repeats) {
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  std::size_t(threads));
  LbmBenchResult r;
  r.threads = threads > 0 ? threads
                          : int(tbb::global_control::active_value(
                                tbb::global_control::max_allowed_parallelism));
  r.n = n;
  r.steps = steps;

  Lattice lat({n, n, n});
  const double k = 2.0 * M_PI / n, u0 = 0.02;
  lat.set_equilibrium([](int, int, int) { return 1.0; },
                      [&](int i, int j, int) {
                        return std::array<double, 3>{u0 * std::sin(k * i) * std::cos(k * j),
                                                     -u0 * std::cos(k * i) * std::sin(k * j), 0.0};
                      });
  // The same periodic flow with single-precision storage.
  Lattice lat_single({n, n, n}, {0, Precision::single_precision});
  lat_single.set_equilibrium([](int, int, int) { return 1.0; },
                             [&](int i, int j, int) {
                               return std::array<double, 3>{u0 * std::sin(k * i) * std::cos(k * j),
                                                            -u0 * std::cos(k * i) * std::sin(k * j), 0.0};
                             });
  // The bounded box: the same size, flow driven by a density difference between the x
  // faces through a square duct (no-slip walls at y and z).
  Lattice box({n, n, n});
  const Flag in = box.add_boundary({"inlet", BoundaryKind::pressure, 1.001, {0, 0, 0}, true});
  const Flag out = box.add_boundary({"outlet", BoundaryKind::pressure, 0.999, {0, 0, 0}, true});
  box.set_face(Face::x_min, in);
  box.set_face(Face::x_max, out);
  for (Face f : {Face::y_min, Face::y_max, Face::z_min, Face::z_max}) box.set_face(f, solid_flag);
  box.finalize();
  r.bounded_links = (long long)(box.wall_links().size() + box.pressure_links().size());
  const double tau = 0.6;
  const Bgk bgk(tau);
  const Trt trt(tau, 3.0 / 16.0);
  const Regularized reg(tau);
  // Interleaved rounds, best of each: on a shared machine the load changes from second
  // to second, and interleaving keeps the triad and the kernels under the same load.
  // About 7 * repeats * (steps + 1) * n^3 / (mlups * 1e6) s with the single lattice.
  for (int round = 0; round < repeats; ++round) {
    r.triad_gbs_stream = std::max(r.triad_gbs_stream, triad_gbs(2));
    r.mlups_bgk = std::max(r.mlups_bgk, time_operator(lat, bgk, steps, 1));
    r.mlups_trt = std::max(r.mlups_trt, time_operator(lat, trt, steps, 1));
    r.mlups_regularized = std::max(r.mlups_regularized, time_operator(lat, reg, steps, 1));
    r.mlups_bounded = std::max(r.mlups_bounded, time_operator(box, trt, steps, 1));
    r.mlups_single = std::max(r.mlups_single, time_operator(lat_single, trt, steps, 1));
  }
  r.bytes_per_cell_storage_single = double(storage_bytes_per_cell(Precision::single_precision));
  r.bytes_per_cell_single = 2.0 * r.bytes_per_cell_storage_single;
  r.bytes_per_cell_storage = double(storage_bytes_per_cell(Precision::double_precision));
  r.triad_gbs_actual = r.triad_gbs_stream * 32.0 / 24.0;
  r.roofline_mlups = r.triad_gbs_actual * 1e9 / r.bytes_per_cell * 1e-6;
  r.fraction_bgk = r.mlups_bgk / r.roofline_mlups;
  r.fraction_trt = r.mlups_trt / r.roofline_mlups;
  r.fraction_bounded = r.mlups_bounded / r.roofline_mlups;
  r.roofline_single_mlups = r.triad_gbs_actual * 1e9 / r.bytes_per_cell_single * 1e-6;
  r.fraction_single = r.mlups_single / r.roofline_single_mlups;
  return r;
}

std::string LbmBenchResult::text() const {
  std::ostringstream s;
  s.precision(4);
  s << "LBM benchmark, " << n << "^3 box, " << threads << " thread(s), D3Q19 double,"
    << " in-place (AA pattern) fused stream-collide, " << bytes_per_cell_storage << " B of storage per cell\n"
    << "  triad: " << triad_gbs_stream << " GB/s (STREAM count), " << triad_gbs_actual
    << " GB/s with write-allocate\n"
    << "  roofline: " << roofline_mlups << " MLUPS at " << bytes_per_cell << " B per cell update\n"
    << "  periodic: BGK " << mlups_bgk << " MLUPS (" << 100 * fraction_bgk << "% of roofline), TRT "
    << mlups_trt << " MLUPS (" << 100 * fraction_trt << "%), regularized " << mlups_regularized
    << " MLUPS\n"
    << "  bounded (pressure faces at x, walls at y, z; " << bounded_links << " links): TRT " << mlups_bounded
    << " MLUPS (" << 100 * fraction_bounded << "%), " << 100 * (mlups_bounded / mlups_trt)
    << "% of the periodic box\n"
    << "  single-precision storage (" << bytes_per_cell_storage_single << " B per cell, " << bytes_per_cell_single
    << " B per update): TRT " << mlups_single << " MLUPS (" << 100 * fraction_single << "% of its roofline, "
    << roofline_single_mlups << " MLUPS), " << mlups_single / mlups_trt << "x the double kernel\n"
    << "  (shared machine: timings are noisy; best of repeats)\n";
  return s.str();
}

}  // namespace softsand::lbm
