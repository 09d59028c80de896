// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/rig_verdict.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "p4pcal/analysis/judged_calibration.h"
#include "p4pcal/analysis/triangulate.h"
#include "p4pcal/base/io.h"
#include "base/statistics.h"

namespace p4pcal {
namespace {

// The frames two cameras' used views share.
std::vector<std::string> SharedFrames(const RigCamera& a, const Calibration& own_a, const RigCamera& b, const Calibration& own_b) {
  auto used = [](const RigCamera& c, const Calibration& own) {
    std::vector<std::string> frames;
    for (size_t v = 0; v < own.views.size() && v < c.frames.size(); ++v) {
      if (own.views[v].used) frames.push_back(c.frames[v]);
    }
    std::sort(frames.begin(), frames.end());
    return frames;
  };
  const std::vector<std::string> fa = used(a, own_a), fb = used(b, own_b);
  std::vector<std::string> both;
  std::set_intersection(fa.begin(), fa.end(), fb.begin(), fb.end(), std::back_inserter(both));
  return both;
}

// A camera whose rotation a splined lens absorbs (RigCalibration::RotationAbsorbedByLens): a warning
// that says so, and its centre's least determined axis against the baseline, with the thresholds of
// the pose's (a failure above the larger).
RigFinding CentreDetermination(const RigCalibration& rig, int c, const VerdictOptions& options) {
  const Eigen::Vector3d sigma = rig.CentreCovariance(c).diagonal().cwiseMax(0.0).cwiseSqrt();
  int axis = 0;
  const double worst = sigma.maxCoeff(&axis), baseline = rig.Baseline(c), share = 100 * worst / baseline;
  const char* axes[3] = {"x", "y", "z"};
  const bool failed = share > options.max_relative_sigma_percent;
  RigFinding f{"pose_determination", failed ? Severity::kFailure : Severity::kWarning, "", ""};
  f.summary = rig.names[c] + " from " + rig.names[0] + ": " + RigCalibration::kRotationAbsorbedNote + "; its centre's " +
              axes[axis] + " +- " + FormatNumber(worst, 3) + " (" + FormatNumber(share, 3) + " % of the " +
              FormatNumber(baseline, 5) + " baseline)";
  f.action = failed ? "take frames that both cameras see with the board tilted 20-50 deg about both axes, near and far"
                    : "measure with the rig's triangulated points and lengths (p4pcal triangulate) or its centres; for "
                      "the rotation itself, a parametric model (opencv8, kb4)";
  return f;
}

// Camera c's pose parameter whose sigma is the largest share of its scale (the baseline for a
// translation, 1 rad for a rotation), and the parameter it is most correlated with.
RigFinding PoseDetermination(const RigCalibration& rig, int c, const VerdictOptions& options) {
  if (rig.RotationAbsorbedByLens(c)) return CentreDetermination(rig, c, options);
  const double baseline = rig.Baseline(c);
  double worst = -1, worst_sigma = 0;
  int worst_index = -1;
  bool rotation = false;
  for (int i = 0; i < 6; ++i) {
    const int k = rig.ParameterIndex(rig.names[c] + "." + kRigPoseNames[i]);
    if (k < 0) continue;
    const double sigma = std::sqrt(std::max(rig.covariance(k, k), 0.0));
    const double share = 100 * sigma / (i < 3 ? 1.0 : baseline);
    if (share > worst) worst = share, worst_sigma = sigma, worst_index = k, rotation = i < 3;
  }
  RigFinding f{"pose_determination", Severity::kOk, "", ""};
  if (worst_index < 0) return f;
  int partner = -1;
  double correlation = 0;
  for (int j = 0; j < rig.covariance.rows(); ++j) {
    const double denominator = std::sqrt(rig.covariance(worst_index, worst_index) * rig.covariance(j, j));
    const double r = j == worst_index || !(denominator > 0) ? 0.0 : rig.covariance(worst_index, j) / denominator;
    if (std::abs(r) > std::abs(correlation)) correlation = r, partner = j;
  }
  const std::string& name = rig.parameter_names[worst_index];
  f.summary = name + " +- " + FormatNumber(rotation ? worst_sigma * 180 / M_PI : worst_sigma, 3) +
              (rotation ? " deg (" : " (") + FormatNumber(worst, 3) + " % of " +
              (rotation ? std::string("a radian") : "the " + FormatNumber(baseline, 5) + " baseline") + ")" +
              (partner >= 0 ? "; most correlated with " + rig.parameter_names[partner] + " (" + FormatNumber(correlation, 3) + ")" : "");
  if (worst <= std::min(options.warn_relative_sigma_percent, options.max_relative_sigma_percent)) return f;
  const bool failed = worst > options.max_relative_sigma_percent;
  f.severity = failed ? Severity::kFailure : Severity::kWarning;
  f.summary = std::string(failed ? "the frames do not determine " : "the frames determine poorly ") + f.summary +
              (partner >= 0 && std::abs(correlation) > 0.9 ? ": they trade against each other in these frames" : "");
  f.action = "take frames that both cameras see with the board tilted 20-50 deg about both axes, near and far";
  return f;
}

// How many frames each pair of cameras shares.
RigFinding FramesPerPair(const RigCalibration& rig) {
  RigFinding f{"frames_per_pair", Severity::kOk, "", ""};
  std::string none;
  for (size_t a = 0; a < rig.names.size(); ++a) {
    for (size_t b = a + 1; b < rig.names.size(); ++b) {
      const std::string pair = rig.names[a] + "-" + rig.names[b];
      const int n = rig.shared_frames(a, b);
      if (n == 0) {
        none += (none.empty() ? "" : ", ") + pair;
      } else {
        f.summary += (f.summary.empty() ? "" : ", ") + pair + " " + std::to_string(n);
      }
    }
  }
  f.summary = "frames shared: " + f.summary + (none.empty() ? "" : "; none (joined through the others): " + none);
  return f;
}

RigFinding PointPrecision(const std::vector<RigCamera>& cameras, const RigCalibration& rig) {
  double range = cameras[0].options.working_range_mm;
  if (!(range > 0)) {
    std::vector<double> distances;
    for (const Pose& p : rig.reference_from_target) distances.push_back(p.translation_mm.norm());
    range = internal::Median(distances);
  }
  RigFinding f{"point_precision", Severity::kOk, "", ""};
  const StatusOr<AxisPrecision> p = PrecisionOnAxis(rig, range);
  if (!p.ok()) {
    f.severity = Severity::kWarning;
    f.summary = "no point precision at the working range: " + p.status().message();
    f.action = "give the working range where the cameras overlap";
    return f;
  }
  f.summary = "a point at " + FormatNumber(range, 4) + " mm on " + rig.names[0] + "'s axis: sigma_z " +
              FormatNumber(std::hypot(p->calibration_sigma_mm(2), p->observation_sigma_mm(2)), 3) + " mm (calibration " +
              FormatNumber(p->calibration_sigma_mm(2), 3) + " mm, observation " + FormatNumber(p->observation_sigma_mm(2), 3) +
              " mm at " + FormatNumber(rig.sigma_px, 3) + " px); averaging " +
              FormatNumber(p->observations_until_calibration_dominates, 3) +
              " observations leaves the calibration's part the larger";
  if (p->nearly_parallel) {
    f.severity = Severity::kWarning;
    f.action = "the rays are nearly parallel there (sigma_z above a tenth of the range): a wider baseline";
  }
  return f;
}

}  // namespace

Severity RigVerdict::severity() const {
  Severity worst = Severity::kOk;
  for (const Verdict& v : cameras) worst = std::max(worst, v.severity());
  for (const RigFinding& f : findings) worst = std::max(worst, f.severity);
  return worst;
}

Usability RigVerdict::usability() const {
  Usability worst = Usability::kUsable;
  for (const Verdict& v : cameras) worst = std::max(worst, v.usability());
  for (const RigFinding& f : findings) {
    if (f.severity == Severity::kFailure) worst = std::max(worst, f.failure_means);
  }
  return worst;
}

StatusOr<RigVerdict> JudgeRig(const PlanarTarget& target, const std::vector<RigCamera>& cameras,
                              const RigCalibration& rig, const VerdictOptions& options) {
  if (cameras.size() != rig.names.size() || rig.cameras.size() != rig.names.size()) {
    return Status::Error("the rig's cameras are not the ones it was calibrated from");
  }
  RigVerdict out;
  for (size_t c = 0; c < cameras.size(); ++c) {
    StatusOr<Verdict> v = JudgeCalibrationOf(target, cameras[c].views, cameras[c].options, rig.cameras[c], options);
    if (!v.ok()) return v.status().WithContext("camera " + rig.names[c]);
    out.cameras.push_back(std::move(*v));
  }
  for (size_t a = 0; a < cameras.size(); ++a) {
    for (size_t b = a + 1; b < cameras.size(); ++b) {
      const std::vector<std::string> both = SharedFrames(cameras[a], rig.cameras[a], cameras[b], rig.cameras[b]);
      if (both.size() != 1) continue;
      out.findings.push_back({"shared_frames", Severity::kWarning,
                              "cameras " + rig.names[a] + " and " + rig.names[b] + " share one frame (" + both[0] +
                                  "): their relative pose rests on one view of the board",
                              "take more frames that both see, the board tilted and in different places"});
    }
  }
  out.findings.push_back(FramesPerPair(rig));
  for (size_t c = 1; c < cameras.size(); ++c) out.findings.push_back(PoseDetermination(rig, static_cast<int>(c), options));
  if (rig.conditional) {
    out.findings.push_back({"conditional", Severity::kWarning, rig.note,
                            "give each camera's intrinsics as a prior (with their covariance) instead of holding them"});
  }
  out.findings.push_back(PointPrecision(cameras, rig));
  // The headline: the worst camera's when it is not usable, else the rig's first warning, a
  // camera's warnings, or the point precision.
  const Usability usability = out.usability();
  for (size_t c = 0; c < out.cameras.size() && out.headline.empty(); ++c) {
    if (usability != Usability::kUsable && out.cameras[c].usability() == usability) out.headline = rig.names[c] + ": " + out.cameras[c].headline;
  }
  for (const RigFinding& f : out.findings) {
    if (out.headline.empty() && f.severity != Severity::kOk) out.headline = "usable, with warnings: " + f.summary;
  }
  for (size_t c = 0; c < out.cameras.size() && out.headline.empty(); ++c) {
    if (out.cameras[c].severity() != Severity::kOk) out.headline = rig.names[c] + ": " + out.cameras[c].headline;
  }
  if (out.headline.empty()) out.headline = "usable: " + out.findings.back().summary;
  return out;
}

}  // namespace p4pcal
