// SPDX-License-Identifier: Apache-2.0
// The tests of residual_tests.h at a solution of the calibration problem (problem.h); calibrate.cc
// runs them after the solve.
#pragma once

#include "p4pcal/base/camera.h"
#include "p4pcal/calibration/residual_tests.h"
#include "calibration/problem.h"

namespace p4pcal::internal {

ResidualTests TestResiduals(const Problem& problem, const Normal& normal, const Intrinsics& camera);

}  // namespace p4pcal::internal
