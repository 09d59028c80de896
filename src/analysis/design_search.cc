// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/design_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <cstdlib>
#include <sstream>

#include "p4pcal/analysis/rig_budget.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"

namespace p4pcal {
namespace {

// Values of a grid step closer than this share of the step to max are max itself (max is always
// the last value, whatever rounding min + k step gives).
constexpr double kStepRounding = 1e-9;

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, separator);) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

std::string AttitudeDeg(const Attitude& a) {
  return "(" + FormatNumber(DegFromRad(a.azimuth_rad), 6) + ", " + FormatNumber(DegFromRad(a.pitch_rad), 6) + ", " +
         FormatNumber(DegFromRad(a.roll_rad), 6) + ") deg";
}

double TargetExtentMm(const PlanarTarget& target) {
  if (target.points_mm.empty()) return 0;
  Eigen::Vector2d lo = target.points_mm[0], hi = target.points_mm[0];
  for (const Eigen::Vector2d& p : target.points_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).maxCoeff();
}

double CostOf(const DesignCostSpec& cost, const std::vector<DesignVariable>& vary, const std::vector<double>& values,
              const SystemDesign& design) {
  switch (cost.kind) {
    case DesignCost::kTargetExtent:
      return TargetExtentMm(design.target);
    case DesignCost::kTargetPoints:
      return design.target.size();
    case DesignCost::kVariable:
      break;
  }
  for (size_t i = 0; i < vary.size(); ++i) {
    if (vary[i].key == cost.key) return values[i];
  }
  return 0;  // unreachable: DesignCostSpec::Parse accepts only a varied key
}

// The budgets' worst value per quantity against the requirement.
DesignCandidate Evaluate(const std::vector<Budget>& budgets, const PoseRequirement& requirement) {
  DesignCandidate c;
  std::vector<const Budget*> where(6, nullptr);
  for (const Budget& b : budgets) {
    const Vector6d q = b.term(BudgetSource::kTotal).first_order.cwiseAbs();
    for (int i = 0; i < 6; ++i) {
      if (where[i] == nullptr || q(i) > c.worst_predicted(i)) {
        c.worst_predicted(i) = q(i);
        where[i] = &b;
      }
    }
  }
  for (int i = 0; i < 6; ++i) {
    const double required = requirement.max_sigma(i);
    c.ratio(i) = std::isfinite(required) ? c.worst_predicted(i) / required : 0.0;
  }
  c.ratio.maxCoeff(&c.binding_quantity);
  if (const Budget* b = where[c.binding_quantity]) {
    c.binding_where = AttitudeDeg(b->nominal_attitude) + ", " + EstimatorName(b->estimator);
  }
  return c;
}

// A design against both requirements: the attitude budgets' (when one is required) and the rig's
// point budget (when a point sigma is).
StatusOr<DesignCandidate> Evaluate(const SystemDesign& design, const DesignSearchOptions& options) {
  std::vector<Budget> budgets;
  if (!options.requirement.empty()) {
    StatusOr<std::vector<Budget>> computed = ComputeDesignBudgets(design);
    if (!computed.ok()) return computed.status();
    budgets = std::move(*computed);
  }
  DesignCandidate c = Evaluate(budgets, options.requirement);
  if (!(options.required_point_sigma_mm > 0)) return c;
  StatusOr<std::vector<RigPointBudget>> points = ComputeRigBudget(design);
  if (!points.ok()) return points.status().WithContext("rig");
  for (size_t i = 0; i < points->size(); ++i) {
    const Eigen::Vector3d sigma = (*points)[i].Sigma((*points)[i].Total());
    int axis = 0;
    if (sigma.maxCoeff(&axis) > c.worst_point_sigma_mm || i == 0) {
      c.worst_point_sigma_mm = sigma(axis);
      c.point_where = "point " + std::to_string(i + 1) + ", " + "xyz"[axis];
    }
  }
  c.point_ratio = c.worst_point_sigma_mm / options.required_point_sigma_mm;
  return c;
}

// Confirmed when every trial estimated and no row's Monte Carlo RMS exceeds a requirement by more
// than three standard errors of an RMS of the row's trials (one trial: a systematic error, exact).
bool ConfirmedByMonteCarlo(const std::vector<SimulationRow>& rows, const PoseRequirement& requirement,
                           Vector6d* worst_rms) {
  bool confirmed = true;
  worst_rms->setZero();
  for (const SimulationRow& row : rows) {
    const Vector6d rms = row.McRms();
    const double slack = row.trials > 1 ? 3.0 / std::sqrt(2.0 * row.trials) : 0.0;
    if (row.failures > 0) confirmed = false;
    for (int i = 0; i < 6; ++i) {
      (*worst_rms)(i) = std::max((*worst_rms)(i), rms(i));
      if (rms(i) > requirement.max_sigma(i) * (1.0 + slack)) confirmed = false;
    }
  }
  return confirmed;
}

// With a point requirement: the rig's Monte Carlo (SimulateRigBudget) within it, every point's
// every axis, by three standard errors of an RMS; true without one.
StatusOr<bool> PointsConfirmed(const SystemDesign& design, const DesignSearchOptions& options, double* worst_rms_mm) {
  *worst_rms_mm = 0;
  if (!(options.required_point_sigma_mm > 0)) return true;
  StatusOr<RigCalibration> rig = DesignRig(design);
  if (!rig.ok()) return rig.status();
  RigSimulationOptions simulate;
  simulate.trials = options.trials;
  simulate.seed = options.seed;
  simulate.run.threads = options.run.threads;
  StatusOr<std::vector<RigPointSimulation>> rows =
      SimulateRigBudget(*rig, design.rig->points_mm, design.errors.image_noise_px, simulate);
  if (!rows.ok()) return rows.status().WithContext("rig");
  bool confirmed = true;
  for (const RigPointSimulation& r : *rows) {
    *worst_rms_mm = std::max(*worst_rms_mm, r.rms_mm.maxCoeff());
    if (r.trials < options.trials) confirmed = false;
    if (r.rms_mm.maxCoeff() > options.required_point_sigma_mm * (1.0 + 3.0 / std::sqrt(2.0 * r.trials))) confirmed = false;
  }
  return confirmed;
}

std::vector<double> ValuesAt(const std::vector<DesignVariable>& vary, long long index) {
  std::vector<double> values(vary.size());
  for (size_t i = 0; i < vary.size(); ++i) {
    const long long n = vary[i].count();
    values[i] = vary[i].value(static_cast<int>(index % n));
    index /= n;
  }
  return values;
}

// Monte Carlo of the designs that meet the budget, cheapest first, until one is confirmed (met) or
// options.max_confirmations have been refuted; *result holds the last one tried.
Status ConfirmCheapest(const DesignBuilder& build, const DesignSearchOptions& options,
                       const std::vector<DesignCandidate>& meeting, DesignSearchResult* result) {
  SimulateOptions simulate;
  simulate.trials = options.trials;
  simulate.seed = options.seed;
  simulate.run.threads = options.run.threads;
  simulate.noise_model = options.noise_model;
  simulate.sources = {BudgetSource::kTotal};
  for (size_t i = 0; i < meeting.size() && i < static_cast<size_t>(options.max_confirmations); ++i) {
    StatusOr<SystemDesign> design = build(meeting[i].values);
    if (!design.ok()) return design.status();
    std::vector<SimulationRow> rows;
    if (!options.requirement.empty()) {
      StatusOr<std::vector<SimulationRow>> simulated = Simulate(*design, simulate);
      if (!simulated.ok()) return simulated.status();
      rows = std::move(*simulated);
    }
    StatusOr<bool> points_confirmed = PointsConfirmed(*design, options, &result->monte_carlo_worst_point_rms_mm);
    if (!points_confirmed.ok()) return points_confirmed.status();
    result->chosen = meeting[i];
    result->design = std::move(*design);
    result->monte_carlo = std::move(rows);
    if (ConfirmedByMonteCarlo(result->monte_carlo, options.requirement, &result->monte_carlo_worst_rms) && *points_confirmed) {
      result->met = true;
      return Status::Ok();
    }
    result->refuted.push_back(meeting[i]);
  }
  return Status::Ok();
}

}  // namespace

namespace {

// The design file's keys that hold integers (docs/config.md): grid counts and the image size.
bool IsIntegerKey(const std::string& key) {
  return key == "target.cols" || key == "target.rows" || key.rfind("camera.resolution_px", 0) == 0;
}

// MIN:MAX without a step: 100 equal intervals; an integer key every integer, in whole steps
// of at least 1 when the range holds more than 100 of them.
double DefaultStep(const std::string& key, double min, double max) {
  const double step = (max - min) / kDefaultDesignIntervals;
  return IsIntegerKey(key) ? std::max(1.0, std::ceil(step - kStepRounding)) : step;
}

}  // namespace

StatusOr<DesignVariable> DesignVariable::Parse(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return Status::Error("'" + text + "': must be KEY=MIN:MAX[:STEP]");
  DesignVariable v;
  v.key = text.substr(0, eq);
  const std::vector<std::string> parts = Split(text.substr(eq + 1), ':');
  if (parts.size() < 2 || parts.size() > 3) return Status::Error(v.key + ": must be MIN:MAX[:STEP]");
  double* fields[] = {&v.min, &v.max, &v.step};
  for (size_t i = 0; i < parts.size(); ++i) {
    char* end = nullptr;
    *fields[i] = std::strtod(parts[i].c_str(), &end);
    if (parts[i].empty() || *end != '\0') return Status::Error(v.key + ": '" + parts[i] + "' is not a number");
  }
  if (parts.size() == 2 && v.min < v.max) v.step = DefaultStep(v.key, v.min, v.max);
  if (Status s = v.Validate(); !s.ok()) return s;
  return v;
}

StatusOr<std::vector<DesignVariable>> DesignVariable::ParseList(const std::string& text) {
  std::vector<DesignVariable> list;
  for (const std::string& entry : Split(text, ',')) {
    StatusOr<DesignVariable> v = Parse(entry);
    if (!v.ok()) return v.status();
    for (const DesignVariable& other : list) {
      if (other.key == v->key) return Status::Error(v->key + ": varied twice");
    }
    list.push_back(std::move(*v));
  }
  if (list.empty()) return Status::Error("no key to vary (KEY=MIN:MAX[:STEP],...)");
  return list;
}

Status DesignVariable::Validate() const {
  if (key.empty()) return Status::Error("a varied key is empty");
  if (!std::isfinite(min) || !std::isfinite(max) || !std::isfinite(step)) {
    return Status::Error(key + ": MIN, MAX and STEP must be finite");
  }
  if (min > max) return Status::Error(key + ": MIN " + FormatNumber(min) + " is above MAX " + FormatNumber(max));
  if (step < 0) return Status::Error(key + ": STEP must not be negative");
  if (step > 0 && (max - min) / step + 1 > kMaxDesignCandidates) {
    return Status::Error(key + ": more than " + std::to_string(kMaxDesignCandidates) + " values");
  }
  return Status::Ok();
}

int DesignVariable::count() const {
  if (min == max) return 1;
  if (step == 0) return 2;
  const double steps = (max - min) / step;
  const long long whole = static_cast<long long>(std::floor(steps + kStepRounding));
  return static_cast<int>(whole + 1 + (steps - whole > kStepRounding ? 1 : 0));
}

double DesignVariable::value(int index) const {
  if (index >= count() - 1) return max;
  return step == 0 ? min : min + index * step;
}

StatusOr<DesignCostSpec> DesignCostSpec::Parse(const std::string& name, const std::vector<DesignVariable>& vary) {
  DesignCostSpec cost;
  if (name.empty() || name == "target_extent_mm") return cost;
  if (name == "target_points") {
    cost.kind = DesignCost::kTargetPoints;
    return cost;
  }
  for (const DesignVariable& v : vary) {
    if (v.key == name) {
      cost.kind = DesignCost::kVariable;
      cost.key = name;
      return cost;
    }
  }
  return Status::Error("'" + name + "': must be target_extent_mm, target_points or a varied key");
}

std::string DesignCostSpec::Name() const {
  switch (kind) {
    case DesignCost::kTargetExtent:
      return "target_extent_mm";
    case DesignCost::kTargetPoints:
      return "target_points";
    case DesignCost::kVariable:
      break;
  }
  return key;
}

Status DesignSearchOptions::Validate() const {
  if (requirement.empty() && !(required_point_sigma_mm > 0)) return Status::Error("required sigma: no quantity is required");
  if (!std::isfinite(required_point_sigma_mm) || required_point_sigma_mm < 0) {
    return Status::Error("required_point_sigma_mm: expected 0 (none) or a positive number of mm");
  }
  if (vary.empty()) return Status::Error("vary: no key to vary");
  long long total = 1;
  for (const DesignVariable& v : vary) {
    if (Status s = v.Validate(); !s.ok()) return s;
    total *= v.count();
    if (total > kMaxDesignCandidates) {
      return Status::Error("vary: more than " + std::to_string(kMaxDesignCandidates) + " designs; widen the steps");
    }
  }
  if (trials < 2 || trials > kMaxSimulationTrials) {
    return Status::Error("trials: must be within 2 .. " + std::to_string(kMaxSimulationTrials));
  }
  if (Status s = run.Validate(); !s.ok()) return s;
  if (max_confirmations < 1) return Status::Error("max_confirmations: must be at least 1");
  return Status::Ok();
}

StatusOr<DesignSearchResult> SearchDesigns(const DesignBuilder& build, const DesignSearchOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  long long total = 1;
  for (const DesignVariable& v : options.vary) total *= v.count();

  DesignSearchResult result;
  std::vector<DesignCandidate> meeting;
  bool have_closest = false;
  DesignCandidate closest;
  for (long long index = 0; index < total; ++index) {
    if (index % 64 == 0) options.run.Report(index, total);
    const std::vector<double> values = ValuesAt(options.vary, index);
    StatusOr<SystemDesign> design = build(values);
    StatusOr<DesignCandidate> evaluated =
        design.ok() ? Evaluate(*design, options) : StatusOr<DesignCandidate>(design.status());
    if (!evaluated.ok()) {
      // A build error names its values (DesignBuilder); a budget's is named here.
      if (result.invalid++ == 0) {
        result.first_invalid = design.ok() ? DesignValuesText(options.vary, values) + ": " + evaluated.status().message()
                                           : evaluated.status().message();
      }
      continue;
    }
    ++result.evaluated;
    DesignCandidate candidate = std::move(*evaluated);
    candidate.values = values;
    candidate.cost = CostOf(options.cost, options.vary, values, *design);
    if (candidate.meets()) {
      meeting.push_back(std::move(candidate));
    } else if (!have_closest || candidate.WorstRatio() < closest.WorstRatio()) {
      closest = std::move(candidate);
      have_closest = true;
    }
  }
  options.run.Report(total, total);
  if (result.evaluated == 0) return Status::Error("no design of the grid could be built: " + result.first_invalid);
  result.meeting_budget = static_cast<int>(meeting.size());

  // Cheapest first; of equal cost, the one with the most margin.
  std::stable_sort(meeting.begin(), meeting.end(), [](const DesignCandidate& a, const DesignCandidate& b) {
    return a.cost != b.cost ? a.cost < b.cost : a.WorstRatio() < b.WorstRatio();
  });
  if (!meeting.empty()) {
    if (Status s = ConfirmCheapest(build, options, meeting, &result); !s.ok()) return s;
    return result;  // the cheapest confirmed one, else the cheapest refuted one with its Monte Carlo
  }
  result.chosen = closest;
  StatusOr<SystemDesign> design = build(closest.values);
  if (!design.ok()) return design.status();
  result.design = std::move(*design);
  return result;
}

std::string DesignValuesText(const std::vector<DesignVariable>& vary, const std::vector<double>& values) {
  std::string text;
  for (size_t i = 0; i < vary.size() && i < values.size(); ++i) {
    text += (i ? ", " : "") + vary[i].key + " = " + FormatNumber(values[i], 12);
  }
  return text;
}

Vector6d WorstTotal(const std::vector<Budget>& budgets) {
  Vector6d worst = Vector6d::Zero();
  for (const Budget& b : budgets) worst = worst.cwiseMax(b.term(BudgetSource::kTotal).first_order.cwiseAbs());
  return worst;
}

}  // namespace p4pcal
