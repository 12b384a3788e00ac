#pragma once
// Work shared over std::threads: the one parallel loop of every module (nbv's CPU backend,
// mapping's scan insertion and frontiers, planning's legs). Header-only, standard library only.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace parallel {

/// `threads` as a count: 0 (or less) means all hardware threads.
inline int threadCount(int threads) {
  return threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
}

/// The threads worth starting for `items`: threadCount(threads), but no more than one per
/// `min_items` items (starting a thread costs more than a few items), and at least one.
inline std::size_t workerCount(int threads, std::size_t items, std::size_t min_items) {
  const std::size_t most = items / std::max<std::size_t>(1, min_items);
  return std::max<std::size_t>(1, std::min(std::size_t(threadCount(threads)), most));
}

/// body(k) for every k in [0, n), handed out one at a time to `threads` threads (the calling
/// thread among them; 0 = all hardware threads), so that uneven items even out.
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

/// body(begin, end) over `threads` contiguous chunks of [0, n) of equal size (the calling
/// thread takes the first), for loops whose items cost alike and are cheap one by one.
template <typename F>
void parallelForChunks(std::size_t n, int threads, F&& body) {
  const std::size_t chunks = std::max<std::size_t>(1, std::min<std::size_t>(n, std::size_t(threadCount(threads))));
  const std::size_t size = (n + chunks - 1) / std::max<std::size_t>(1, chunks);
  std::vector<std::thread> pool;
  for (std::size_t c = 1; c < chunks; ++c) {
    const std::size_t b = std::min(n, c * size), e = std::min(n, b + size);
    pool.emplace_back([&body, b, e] { body(b, e); });
  }
  body(std::size_t(0), std::min(n, size));
  for (auto& t : pool) t.join();
}

}  // namespace parallel
