// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/estimators/estimator_names.h"

#include <sstream>

#include "p4pcal/base/names.h"

namespace p4pcal {

constexpr NamedValue<Estimator> kEstimatorNames[] = {
    {Estimator::kPaper, "paper"},
    {Estimator::kClosedForm, "closed_form"},
    {Estimator::kRefined, "refined"},
};

const char* EstimatorName(Estimator value) { return NameOf(kEstimatorNames, value); }

StatusOr<Estimator> ParseEstimator(const std::string& name) { return ParseName(kEstimatorNames, name, "estimator"); }

std::vector<std::string> EstimatorNames() { return NamesOf(kEstimatorNames); }

StatusOr<std::vector<Estimator>> ParseEstimatorList(const std::string& names) {
  std::vector<Estimator> estimators;
  std::stringstream stream(names);
  std::string name;
  while (std::getline(stream, name, ',')) {
    StatusOr<Estimator> e = ParseEstimator(name);
    if (!e.ok()) return e.status();
    estimators.push_back(*e);
  }
  if (estimators.empty()) return Status::Error("empty estimator list");
  return estimators;
}

}  // namespace p4pcal
