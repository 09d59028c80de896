// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/pose_requirement.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"

namespace p4pcal {

namespace {

constexpr const char* kQuantities[6] = {"azimuth", "pitch", "roll", "tx", "ty", "tz"};

}  // namespace

const char* PoseQuantityName(int index) { return index >= 0 && index < 6 ? kQuantities[index] : "?"; }

StatusOr<PoseRequirement> PoseRequirement::Parse(const std::string& text) {
  PoseRequirement r;
  std::stringstream in(text);
  int count = 0;
  for (std::string item; std::getline(in, item, ',');) {
    if (count == 6) return Status::Error("'" + text + "': at most 6 values (azimuth, pitch, roll deg, tx, ty, tz mm)");
    char* end = nullptr;
    const double value = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(value > 0) || !std::isfinite(value)) {
      return Status::Error("'" + text + "': sigma of " + kQuantities[count] + " must be a number > 0 (" +
                           (count < 3 ? "deg" : "mm") + "), got '" + item + "'");
    }
    r.max_sigma(count) = count < 3 ? RadFromDeg(value) : value;
    ++count;
  }
  if (count != 3 && count != 6) {
    return Status::Error("'" + text + "': expected AZ,PITCH,ROLL (deg) or AZ,PITCH,ROLL,TX,TY,TZ (deg, mm)");
  }
  return r;
}

std::string PoseRequirement::Unmet(const Vector6d& sigmas) const {
  for (int q = 0; q < 6; ++q) {
    if (sigmas(q) <= max_sigma(q)) continue;
    const bool angle = q < 3;
    const double scale = angle ? DegFromRad(1.0) : 1.0;
    return std::string("sigma_") + kQuantities[q] + " " + FormatNumber(sigmas(q) * scale, 3) + (angle ? " deg" : " mm") +
           " > " + FormatNumber(max_sigma(q) * scale, 3) + (angle ? " deg" : " mm");
  }
  return "";
}

}  // namespace p4pcal
