// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/option_fields.h"

#include <cerrno>
#include <cstdlib>
#include <string>

namespace p4pcal {

namespace {

struct UnitSuffix {
  const char* suffix;
  const char* unit;
};
constexpr UnitSuffix kUnitSuffixes[] = {{"_px", "px"}, {"_mm", "mm"}, {"_deg", "deg"}, {"_percent", "%"}};

// The suffix of `name` that names its unit, or nullptr.
const UnitSuffix* UnitSuffixOf(const std::string& name) {
  for (const UnitSuffix& u : kUnitSuffixes) {
    const std::string suffix(u.suffix);
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) return &u;
  }
  return nullptr;
}

}  // namespace

bool ParseFieldSeed(const std::string& text, uint64_t* seed) {
  if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
  if (errno != 0 || v > kMaxSeed) return false;
  *seed = v;
  return true;
}

std::string FlagOfField(const std::string& name) {
  const UnitSuffix* u = UnitSuffixOf(name);
  std::string flag = u ? name.substr(0, name.size() - std::string(u->suffix).size()) : name;
  for (char& c : flag) c = c == '_' ? '-' : c;
  return "--" + flag;
}

std::string UnitOfField(const std::string& name) {
  const UnitSuffix* u = UnitSuffixOf(name);
  return u ? u->unit : "";
}

Status FieldError(const char* name, const char* meaning, const std::string& got) {
  return Status::Error(std::string(name) + ": expected " + meaning + ", got " + got);
}

bool ParseFieldNumber(const std::string& text, double* value) {
  if (text.empty() || text.find_first_of(" \t\n") != std::string::npos) return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno != ERANGE;
}

}  // namespace p4pcal
