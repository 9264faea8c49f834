#pragma once
// Benchmark of the LBM kernel (wired by apps/ as `softsand bench lbm`): MLUPS on an n^3
// periodic box for each operator, a STREAM-triad-like bandwidth at the same thread count,
// and the roofline of the scheme.
//
// Bytes per cell update of the two-lattice pull scheme: 19 doubles read from src, 19
// written to dst, and 19 read by write-allocate (the dst lines are fetched before they
// are overwritten: ordinary stores), 3 * 19 * 8 = 456 B. The triad a[i] = b[i] + s c[i]
// moves 32 B per element with write-allocate (STREAM counts 24). The roofline is
//   roofline_mlups = (triad_bytes_per_s with write-allocate) / 456 B.
// Without write-allocate (non-temporal stores) the scheme would need 304 B per update.
#include <string>

namespace softsand::lbm {

struct LbmBenchResult {
  int threads = 1;
  int n = 128;
  int steps = 0;
  // Ordinary stores (456 B per update with the write-allocate).
  double mlups_bgk = 0, mlups_trt = 0, mlups_regularized = 0;
  // Non-temporal stores (304 B per update): the Solver's default kernel on AVX-512 builds.
  double mlups_bgk_streaming = 0, mlups_trt_streaming = 0;
  double triad_gbs_stream = 0;  // STREAM convention: 24 B per element
  double triad_gbs_actual = 0;  // with the write-allocate: 32 B per element
  double bytes_per_cell = 456;
  double roofline_mlups = 0;            // triad_gbs_actual / 456 B (ordinary stores)
  double roofline_mlups_streaming = 0;  // triad_gbs_actual / 304 B (non-temporal stores)
  double fraction_bgk = 0, fraction_trt = 0;  // ordinary mlups / roofline_mlups
  double fraction_bgk_streaming = 0, fraction_trt_streaming = 0;  // vs roofline_streaming
  std::string text() const;
};

// Runs at `threads` threads (0: the default). n = 128 is the reference box; `steps` timed
// steps per operator after a one-step warm-up, in `repeats` interleaved rounds of
// (triad, each kernel), best of each. About 6 * repeats * (steps + 1) * n^3 /
// (mlups * 1e6) s plus ~0.1 s of triad per round: ~15 s at the defaults on one core.
LbmBenchResult bench_lbm(int threads, int n = 128, int steps = 10, int repeats = 4);

}  // namespace softsand::lbm
