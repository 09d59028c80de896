// SPDX-License-Identifier: Apache-2.0
// One of N contiguous shares of a batch, for splitting it across machines (a Slurm array, GNU
// parallel): share K of N holds the items [n K / N, n (K + 1) / N) of n, in their order, so that
// the shares' outputs, concatenated in order, are the whole batch's.
#pragma once

#include <cstddef>
#include <string>

#include "p4pcal/base/error.h"

namespace p4pcal {

struct Shard {
  int index = 0;  // K - 1
  int count = 1;  // N

  size_t First(size_t n) const { return n * static_cast<size_t>(index) / static_cast<size_t>(count); }
  size_t Last(size_t n) const { return n * static_cast<size_t>(index + 1) / static_cast<size_t>(count); }
  bool whole() const { return count == 1; }
  Status Validate() const;  // 0 <= index < count <= kMaxShards

  // "K/N", 1 <= K <= N <= kMaxShards.
  static StatusOr<Shard> Parse(const std::string& text);
};
inline constexpr int kMaxShards = 100000;

}  // namespace p4pcal
