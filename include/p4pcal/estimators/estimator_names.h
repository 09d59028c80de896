// SPDX-License-Identifier: Apache-2.0
// The pose estimators by name, for designs, budgets and Monte Carlo rows that name an estimator
// without running one (estimator.h runs them).
#pragma once

#include <string>
#include <vector>

#include "p4pcal/base/error.h"

namespace p4pcal {

enum class Estimator {
  kPaper,       // the seed's eq. 7-11 as printed (closed_form.h, kPaper)
  kClosedForm,  // the same, projected onto the nearest rotation
  kRefined,     // Ceres refinement of the reprojection error from closed_form (refine.h)
};

const char* EstimatorName(Estimator estimator);  // "paper", "closed_form", "refined"
StatusOr<Estimator> ParseEstimator(const std::string& name);
std::vector<std::string> EstimatorNames();  // every name, in the enum's order (a flag's choices)
// A comma-separated list such as "paper,closed_form"; names the unknown entry on error.
StatusOr<std::vector<Estimator>> ParseEstimatorList(const std::string& names);

}  // namespace p4pcal
