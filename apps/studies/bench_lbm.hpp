#pragma once
// Benchmark of the LBM kernel (wired by apps/ as `softsand bench lbm`): MLUPS on an n^3
// periodic box for each operator, on a bounded box of the same size (a pressure-driven
// square duct: pressure faces at x, no-slip walls at y and z), a STREAM-triad-like
// bandwidth at the same thread count, and the roofline of the scheme.
//
// Bytes per cell update of the in-place (AA pattern) scheme: 19 doubles read and 19
// written back to the same cache lines, which the read has just brought in (no
// write-allocate traffic): 2 * 19 * 8 = 304 B. The triad a[i] = b[i] + s c[i] moves 32 B
// per element with write-allocate (STREAM counts 24). The roofline is
//   roofline_mlups = (triad_bytes_per_s with write-allocate) / 304 B.
// (The former two-lattice pull moved 456 B: 19 read, 19 written, 19 write-allocated.)
// Single-precision storage (fluid.precision: single) moves 19 floats each way, 152 B; its
// roofline is the same triad over its own bytes per update.
#include <string>

namespace softsand::lbm {

struct LbmBenchResult {
  int threads = 1;
  int n = 128;
  int steps = 0;
  double mlups_bgk = 0, mlups_trt = 0, mlups_regularized = 0;  // periodic box
  double mlups_bounded = 0;     // TRT, pressure faces at x, walls at y and z
  long long bounded_links = 0;  // boundary links of the bounded box
  double triad_gbs_stream = 0;  // STREAM convention: 24 B per element
  double triad_gbs_actual = 0;  // with the write-allocate: 32 B per element
  double bytes_per_cell = 304;  // moved per cell update
  double bytes_per_cell_storage = 152;  // population storage per cell (one set of 19 doubles)
  double roofline_mlups = 0;    // triad_gbs_actual / bytes_per_cell
  double fraction_bgk = 0, fraction_trt = 0, fraction_bounded = 0;  // mlups / roofline_mlups
  double mlups_single = 0;                   // TRT, periodic box, populations stored in single
  double bytes_per_cell_single = 152;        // moved per cell update in single
  double bytes_per_cell_storage_single = 76; // population storage per cell in single
  double roofline_single_mlups = 0;          // triad_gbs_actual / bytes_per_cell_single
  double fraction_single = 0;                // mlups_single / roofline_single_mlups
  std::string text() const;
};

// Runs at `threads` threads (0: the default). n = 128 is the reference box; `steps` timed
// steps per operator after a one-step warm-up, in `repeats` interleaved rounds of
// (triad, each kernel), best of each. About 6 * repeats * (steps + 1) * n^3 /
// (mlups * 1e6) s plus ~0.1 s of triad per round: ~15 s at the defaults on one core.
LbmBenchResult bench_lbm(int threads, int n = 128, int steps = 10, int repeats = 4);

}  // namespace softsand::lbm
