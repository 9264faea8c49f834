#pragma once
// The one place where kernels meet oneTBB. Loops hand a body f(i) (or f(begin, end)) to
// these wrappers; a body writes only to outputs owned by its index, so the result does not
// depend on the number of threads or on scheduling. Reductions go through
// deterministic_sum, whose summation tree depends only on n and the grain, never on the
// thread count.
#include <cstddef>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <vector>

namespace softsand {

// f(i) for i in [0, n).
template <class F>
void parallel_for(std::size_t n, F&& f, std::size_t grain = 256) {
  if (n == 0) return;
  if (n <= grain) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
                    });
}

// f(begin, end) over chunks of [0, n); useful when a body keeps per-chunk scratch.
template <class F>
void parallel_for_chunks(std::size_t n, F&& f, std::size_t grain = 256) {
  if (n == 0) return;
  if (n <= grain) {
    f(std::size_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end()); });
}

// Sum of value(i) over [0, n) in a fixed order: blocks of `block` indices are summed
// serially in parallel, then the block sums are added serially. Same bits for any thread
// count. T needs T{} as zero and operator+=.
template <class T, class F>
T deterministic_sum(std::size_t n, F&& value, std::size_t block = 4096) {
  const std::size_t nblocks = (n + block - 1) / block;
  std::vector<T> partial(nblocks, T{});
  parallel_for(
      nblocks,
      [&](std::size_t b) {
        T s{};
        const std::size_t end = std::min(n, (b + 1) * block);
        for (std::size_t i = b * block; i < end; ++i) s += value(i);
        partial[b] = s;
      },
      1);
  T total{};
  for (const T& p : partial) total += p;
  return total;
}

}  // namespace softsand
