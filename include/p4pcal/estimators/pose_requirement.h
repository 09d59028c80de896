// SPDX-License-Identifier: Apache-2.0
// A required precision of a pose: the largest acceptable 1-sigma of each quantity, and whether
// a pose's covariance meets it (`p4pcal pose --required-sigma`).
#pragma once

#include <limits>
#include <string>

#include "p4pcal/base/error.h"
#include "p4pcal/base/pose.h"

namespace p4pcal {

// The pose quantities' names in their order: azimuth, pitch, roll, tx, ty, tz (index 0..5).
const char* PoseQuantityName(int index);

struct PoseRequirement {
  // Per quantity (azimuth, pitch, roll [rad], tx, ty, tz [mm]); infinity: no requirement.
  Vector6d max_sigma = Vector6d::Constant(std::numeric_limits<double>::infinity());

  // From "AZ,PITCH,ROLL[,TX,TY,TZ]" in deg and mm, each > 0; the error names the entry.
  static StatusOr<PoseRequirement> Parse(const std::string& text);
  bool empty() const { return !max_sigma.array().isFinite().any(); }
  // Empty when `sigmas` (same order and units) meet it; else the first quantity that does not,
  // e.g. "sigma_pitch 0.041 deg > 0.02 deg".
  std::string Unmet(const Vector6d& sigmas) const;
};

}  // namespace p4pcal
