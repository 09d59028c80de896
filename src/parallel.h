// Private: the one thread loop of the library. Items are taken in order, in blocks, by the
// calling thread and `threads - 1` workers; only the calling thread reports progress, after each
// block it finishes, with the count finished so far (and once more at the end when it missed it).
// Each thread calls its own copy of `body`: state a body holds by value (a mutable lambda's
// buffers) is per thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <functional>
#include <thread>
#include <vector>

namespace p4pcal::internal {

inline void ParallelFor(int n, int threads, const std::function<void(int)>& body,
                        const std::function<void(int done, int total)>& progress = nullptr) {
  // Items are handed out in blocks of about 1/8 of a thread's share (1 for a batch of images):
  // per-item atomics on shared counters cost as much as a Monte Carlo trial on another core.
  const int block = std::max(1, n / (8 * std::max(threads, 1)));
  std::atomic<int> next{0}, done{0};
  int reported = 0;
  auto work = [&](bool report) {
    // Each thread calls its own copy of the body: the closure's captures then sit in memory this
    // thread allocated, not beside the calling thread's allocations, whose writes made a worker's
    // reads of a shared closure miss in cache (an eighth of a Monte Carlo run on two threads).
    const std::function<void(int)> local_body = body;
    for (int first = next.fetch_add(block); first < n; first = next.fetch_add(block)) {
      const int last = std::min(n, first + block);
      for (int i = first; i < last; ++i) local_body(i);
      const int finished = done.fetch_add(last - first) + (last - first);
      if (report && progress) progress(reported = finished, n);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  if (progress && n > 0 && reported != n) progress(n, n);
}

}  // namespace p4pcal::internal
