// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/option_fields.h"

#include <cerrno>
#include <cstdlib>
#include <string>

namespace p4pcal {

std::string FlagOfField(const std::string& name) {
  std::string flag = name;
  for (const char* unit : {"_px", "_mm", "_deg", "_percent"}) {
    const std::string suffix(unit);
    if (flag.size() > suffix.size() && flag.compare(flag.size() - suffix.size(), suffix.size(), suffix) == 0) {
      flag.resize(flag.size() - suffix.size());
      break;
    }
  }
  for (char& c : flag) c = c == '_' ? '-' : c;
  return "--" + flag;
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
