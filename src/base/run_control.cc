// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/run_control.h"

#include <algorithm>
#include <string>
#include <thread>

namespace p4pcal {

Status RunControl::Validate() const {
  if (threads < 1 || threads > kMaxThreads) {
    return Status::Error("threads: expected 1 to " + std::to_string(kMaxThreads) + ", got " + std::to_string(threads));
  }
  return Status::Ok();
}

int ThreadsOrEveryCore(int threads) {
  if (threads > 0) return std::min(threads, kMaxThreads);
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, kMaxThreads);
}

}  // namespace p4pcal
