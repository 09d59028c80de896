// SPDX-License-Identifier: Apache-2.0
// How a long call runs: on how many threads, whom it tells of its progress, and whether its
// caller asked it to stop. Every call that takes one (detection of many images, image poses,
// calibration, Monte Carlo, the design search) checks it by the one rule of Validate; the CLI's and
// Python's 0 (every core) becomes a count at their edge, by ThreadsOrEveryCore.
#pragma once

#include <functional>
#include <utility>

#include "p4pcal/base/cancel.h"
#include "p4pcal/base/error.h"

namespace p4pcal {

inline constexpr int kMaxThreads = 256;

struct RunControl {
  // A thread count alone converts: Call(..., 2) runs on two threads.
  RunControl(int threads = 1,  // NOLINT: implicit by design
             std::function<void(long long done, long long total)> progress = nullptr,
             const CancelFlag* cancel = nullptr)
      : threads(threads), progress(std::move(progress)), cancel(cancel) {}

  int threads = 1;  // 1 .. kMaxThreads; the results are the same at any count
  // Called from the calling thread after each item (an image, a block of trials, a design) with the
  // items done and in all; null: not called.
  std::function<void(long long done, long long total)> progress;
  // Set: the call stops before its next item (base/cancel.h); null: never.
  const CancelFlag* cancel = nullptr;

  Status Validate() const;  // "threads: expected 1 to 256, got N"
  void Report(long long done, long long total) const {
    if (progress) progress(done, total);
  }
  bool cancelled() const { return Cancelled(cancel); }
};

// `threads` (at most kMaxThreads), or for 0 (or less) every core the machine has, at most kMaxThreads.
int ThreadsOrEveryCore(int threads);

}  // namespace p4pcal
