// SPDX-License-Identifier: Apache-2.0
// A caller's request that a long call stop: the call reads the flag between its items (an image,
// a block of Monte Carlo trials, a solver iteration) and returns Status::Interrupted, or for a
// batch that returns per-item results, leaves the items not reached with status "interrupted".
// Set it from any thread (Python's binding sets it when Ctrl-C arrives); the flag is the
// caller's, held by pointer in the call's options (nullptr: never cancelled).
#pragma once

#include <atomic>

namespace p4pcal {

using CancelFlag = std::atomic<bool>;

inline bool Cancelled(const CancelFlag* flag) { return flag != nullptr && flag->load(std::memory_order_relaxed); }

}  // namespace p4pcal
