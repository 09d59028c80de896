// SPDX-License-Identifier: Apache-2.0
// Private: the one thread loop of the library. Items are taken in order, in blocks, by the
// calling thread and `run.threads - 1` workers; only the calling thread reports progress, after
// each block it finishes, with the count finished so far (and once more at the end when it missed
// it). With `run.cancel` set (base/cancel.h), no thread takes another block.
// Each thread calls its own copy of `body`: state a body holds by value (a mutable lambda's
// buffers) is per thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <climits>
#include <functional>
#include <thread>
#include <vector>

#include "p4pcal/base/run_control.h"

namespace p4pcal::internal {

// Guided self-scheduling (Polychronopoulos & Kuck 1987): each grab takes a quarter of a thread's
// share of what is left, at most `max_block` items. The blocks shrink as the work runs out, so
// the threads finish within about one item of each other (fixed blocks of 1/8 of a share left a
// thread idle for up to a block at the end of each Monte Carlo batch, and a fixed small block paid
// a shared atomic per few trials); about 4 * threads * ln(n) grabs in all. Callers whose items
// take very different times (images) pass max_block = 1.
inline void ParallelFor(int n, const RunControl& run, const std::function<void(int)>& body, int max_block = INT_MAX) {
  const int threads = std::max(run.threads, 1);
  const CancelFlag* const cancel = run.cancel;
  max_block = std::max(max_block, 1);
  std::atomic<int> next{0}, done{0};
  int reported = 0;
  auto work = [&](bool report) {
    // Each thread calls its own copy of the body: the closure's captures then sit in memory this
    // thread allocated, not beside the calling thread's allocations, whose writes made a worker's
    // reads of a shared closure miss in cache (an eighth of a Monte Carlo run on two threads).
    const std::function<void(int)> local_body = body;
    for (;;) {
      int first = next.load(std::memory_order_relaxed);
      int last = first;
      do {
        if (first >= n || Cancelled(cancel)) break;
        last = first + std::min(max_block, std::max(1, (n - first) / (4 * threads)));
      } while (!next.compare_exchange_weak(first, last, std::memory_order_relaxed));
      if (first >= n || Cancelled(cancel)) break;
      for (int i = first; i < last; ++i) local_body(i);
      const int finished = done.fetch_add(last - first) + (last - first);
      if (report) run.Report(reported = finished, n);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  if (n > 0 && reported != n && !Cancelled(cancel)) run.Report(n, n);
}

}  // namespace p4pcal::internal
