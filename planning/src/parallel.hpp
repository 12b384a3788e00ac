#pragma once
// Internal: a small work-sharing loop over [0, n) on `threads` threads (the caller's included;
// 0 = all hardware threads).
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace planning::detail {

/// `threads` as a count: 0 (or less) means all hardware threads.
inline int threadCount(int threads) {
  return threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
}

template <typename F>
void parallelFor(std::size_t n, int threads, F&& body) {
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k; (k = next++) < n;) body(k);
  };
  threads = threadCount(threads);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads && std::size_t(t) < n; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

}  // namespace planning::detail
