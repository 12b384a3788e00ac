#pragma once
// Internal: a loop of one call per thread.
#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace mapping::detail {

/// Runs fn(0..n-1), one call per thread (the last on the calling thread).
template <class F>
void parallelFor(std::size_t n, F&& fn) {
  std::vector<std::thread> pool;
  for (std::size_t i = 0; i + 1 < n; ++i) pool.emplace_back([&fn, i] { fn(i); });
  fn(n - 1);
  for (std::thread& t : pool) t.join();
}

/// The threads to use: `threads`, or all hardware threads for 0; no more than one per `min_items`
/// of `items`, and at least one.
inline std::size_t workerCount(int threads, std::size_t items, std::size_t min_items) {
  const std::size_t wanted = threads > 0 ? std::size_t(threads) : std::max(1u, std::thread::hardware_concurrency());
  return std::max<std::size_t>(1, std::min(wanted, items / std::max<std::size_t>(1, min_items)));
}

}  // namespace mapping::detail
