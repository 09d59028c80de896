// Private: the one thread loop of the library. Items are taken in order by the calling thread
// and `threads - 1` workers; only the calling thread reports progress, after each item it
// finishes, with the count finished so far (and once more at the end when it missed the last).
#pragma once

#include <algorithm>
#include <atomic>
#include <functional>
#include <thread>
#include <vector>

namespace p4pcal::internal {

inline void ParallelFor(int n, int threads, const std::function<void(int)>& body,
                        const std::function<void(int done, int total)>& progress = nullptr) {
  std::atomic<int> next{0}, done{0};
  int reported = 0;
  auto work = [&](bool report) {
    for (int i = next++; i < n; i = next++) {
      body(i);
      const int finished = ++done;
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
