// SPDX-License-Identifier: Apache-2.0
// The choice of a lens model by nested F tests (model_choice.h).
#include "p4pcal/analysis/model_choice.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/base/io.h"
#include "base/statistics.h"

namespace p4pcal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The nested F test of `lean` against `rich` (F, p); NaN where they are not comparable.
std::pair<double, double> NestedF(const Calibration& lean, const Calibration& rich) {
  const int q = lean.degrees_of_freedom - rich.degrees_of_freedom;
  if (lean.n_points != rich.n_points || q <= 0 || rich.degrees_of_freedom <= 0 || !(rich.sigma_px > 0)) return {kNaN, kNaN};
  const double s_lean = lean.sigma_px * lean.sigma_px * lean.degrees_of_freedom;
  const double s_rich = rich.sigma_px * rich.sigma_px * rich.degrees_of_freedom;
  const double f = std::max(0.0, (s_lean - s_rich) / q) / (s_rich / rich.degrees_of_freedom);
  return {f, internal::FDistributionUpperTail(f, q, rich.degrees_of_freedom)};
}

std::string TestText(const ModelCandidate& lean, const ModelCandidate& rich, size_t k) {
  return std::string(CameraModelName(lean.model)) + " against " + CameraModelName(rich.model) + ": F " +
         FormatNumber(lean.f_against_richer[k], 3) + ", p " + FormatNumber(lean.p_against_richer[k], 2);
}

// The leanest candidate that no richer one fits significantly better: every richer one that
// calibrated tested against it at `significance` over their number (Bonferroni: the chance that
// any of them rejects a right model stays within the significance); the summary says why.
void Choose(double significance, ModelChoice* choice) {
  std::vector<ModelCandidate>& c = choice->candidates;
  auto rejected_by = [&](size_t i, size_t k) {  // NaN (not comparable) rejects too
    int tests = 0;
    for (size_t j = i + 1; j < c.size(); ++j) tests += c[j].calibration.has_value();
    return c[i + 1 + k].calibration && !(c[i].p_against_richer[k] >= significance / std::max(tests, 1));
  };
  auto kept_by_tests = [&](size_t i) {
    for (size_t k = 0; k < c[i].p_against_richer.size(); ++k) {
      if (rejected_by(i, k)) return false;
    }
    return true;
  };
  // The richest candidate that calibrated passes (no richer one is tested against it), and one
  // did (ChooseCameraModel checked): the walk stops at it at the latest.
  size_t i = 0;
  while (!(c[i].calibration && kept_by_tests(i))) ++i;
  choice->chosen = static_cast<int>(i);
  std::string why, needed;
  for (size_t k = 0; k < c[i].p_against_richer.size(); ++k) {
    if (c[i + 1 + k].calibration) why += (why.empty() ? "" : "; ") + TestText(c[i], c[i + 1 + k], k);
  }
  for (size_t lean = 0; lean < i; ++lean) {  // the first richer model each leaner one is rejected by
    if (!c[lean].calibration) continue;
    for (size_t k = 0; k < c[lean].p_against_richer.size(); ++k) {
      if (rejected_by(lean, k)) {
        needed += "; " + TestText(c[lean], c[lean + 1 + k], k);
        break;
      }
    }
  }
  choice->summary = OptionFlag(CalibrateOptionFields(), "model", "auto") + " kept " + std::string(CameraModelName(c[i].model)) +
                    (why.empty() ? std::string(": the richest candidate that calibrated")
                                 : ": no richer model fits significantly better (" + why + ")") +
                    (needed.empty() ? "" : "; the leaner ones do not fit as well (" + needed.substr(2) + ")");
}

}  // namespace

std::vector<CameraModel> AutoModelCandidates() {
  return {CameraModel::kPinhole, CameraModel::kOpenCv4, CameraModel::kOpenCv5, CameraModel::kOpenCv8, CameraModel::kSplined};
}

StatusOr<ModelChoice> ChooseCameraModel(const PlanarTarget& target, int width_px, int height_px,
                                        const std::vector<CalibrationView>& views, const CalibrateOptions& options,
                                        double significance) {
  if (!(significance > 0 && significance < 0.5)) return Status::Error("significance: must be in (0, 0.5)");
  ModelChoice choice;
  CalibrateOptions each = options;
  each.pixel_sigma_px = 0.0;  // the tests compare estimated sigmas; a given sigma is applied to the kept model below
  for (CameraModel model : AutoModelCandidates()) {
    each.model = model;
    each.spline_start = CameraModel::kOpenCv8;  // the splined candidate: opencv8's core, knots on its lens
    ModelCandidate candidate;
    candidate.model = model;
    StatusOr<Calibration> c = Calibrate(target, width_px, height_px, views, each);
    if (c.ok()) {
      candidate.calibration = std::move(*c);
      if (!candidate.calibration->projection_uncertainty.empty()) {
        candidate.worst_uncertainty_px = candidate.calibration->projection_uncertainty[0].Range().second;
      }
    } else {
      candidate.status = c.status();
    }
    choice.candidates.push_back(std::move(candidate));
  }
  std::vector<ModelCandidate>& c = choice.candidates;
  for (size_t i = 0; i < c.size(); ++i) {
    for (size_t k = i + 1; k < c.size(); ++k) {
      const auto [f, p] = c[i].calibration && c[k].calibration ? NestedF(*c[i].calibration, *c[k].calibration)
                                                                 : std::pair<double, double>{kNaN, kNaN};
      c[i].f_against_richer.push_back(f);
      c[i].p_against_richer.push_back(p);
    }
  }
  int calibrated = 0;
  for (const ModelCandidate& m : c) calibrated += m.calibration.has_value();
  if (calibrated == 0) return c.front().status.WithContext(OptionFlag(CalibrateOptionFields(), "model", "auto") +
                                                                 ": no candidate calibrates; pinhole");
  Choose(significance, &choice);
  const Calibration& kept = *c[choice.chosen].calibration;
  for (ModelCandidate& m : c) {
    if (!m.calibration || &m == &c[choice.chosen]) continue;
    const Eigen::MatrixXd ck = kept.ParameterCovariance(), cm = m.calibration->ParameterCovariance();
    StatusOr<ProjectionDiff> d = DiffProjections(kept.camera, &ck, m.calibration->camera, &cm);
    if (d.ok() && !d->maps.empty()) {
      m.diff_median_px = d->maps.back().median_px;
      m.diff_p95_sigmas = d->maps.back().sigmas_p95;
    }
  }
  if (options.pixel_sigma_px > 0) {  // the kept model at the sigma the user gave
    each = options;
    each.model = c[choice.chosen].model;
    StatusOr<Calibration> given = Calibrate(target, width_px, height_px, views, each);
    if (!given.ok()) return given.status();
    c[choice.chosen].calibration = std::move(*given);
  }
  return choice;
}

}  // namespace p4pcal
