// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/shard.h"

#include <cstdlib>

namespace p4pcal {

Status Shard::Validate() const {
  if (count < 1 || count > kMaxShards || index < 0 || index >= count) {
    return Status::Error("shard " + std::to_string(index + 1) + "/" + std::to_string(count) + ": expected K/N with 1 <= K <= N <= " +
                         std::to_string(kMaxShards));
  }
  return Status::Ok();
}

StatusOr<Shard> Shard::Parse(const std::string& text) {
  const size_t slash = text.find('/');
  char* end = nullptr;
  if (slash != std::string::npos && slash > 0) {
    const long k = std::strtol(text.c_str(), &end, 10);
    const bool k_ok = end == text.c_str() + slash;
    const long n = std::strtol(text.c_str() + slash + 1, &end, 10);
    if (k_ok && *end == '\0' && slash + 1 < text.size() && n >= 1 && n <= kMaxShards && k >= 1 && k <= n) {
      return Shard{static_cast<int>(k - 1), static_cast<int>(n)};
    }
  }
  return Status::Error("expected K/N with 1 <= K <= N <= " + std::to_string(kMaxShards) + ", got '" + text + "'");
}

}  // namespace p4pcal
