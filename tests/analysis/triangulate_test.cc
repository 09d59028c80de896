// SPDX-License-Identifier: Apache-2.0
// Triangulation with a rig's uncertainty (triangulate.h): the rectified pair's textbook depth
// sigma, and both parts of a point's and a length's sigma against Monte Carlo.
#include "p4pcal/analysis/triangulate.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rig_scenes.h"

namespace p4pcal {
namespace {

using testing::MakeRng;

// A rig as a file would give it: cameras and poses, no calibration covariance (exact).
RigCalibration ExactRig(const std::vector<Intrinsics>& cameras, const std::vector<Pose>& poses, double sigma_px) {
  RigCalibration rig;
  for (size_t c = 0; c < cameras.size(); ++c) rig.names.push_back("cam" + std::to_string(c));
  rig.intrinsics = cameras;
  rig.camera_from_reference = poses;
  rig.covariance = Eigen::MatrixXd::Zero(0, 0);
  rig.sigma_px = sigma_px;
  return rig;
}

std::vector<RigObservation> Observe(const RigCalibration& truth, const std::string& name, const Eigen::Vector3d& x,
                                    double sigma_px, std::mt19937_64* rng) {
  std::normal_distribution<double> noise(0.0, sigma_px);
  std::vector<RigObservation> out;
  for (size_t c = 0; c < truth.names.size(); ++c) {
    Eigen::Vector2d px;
    EXPECT_TRUE(PixelFromCamera(truth.intrinsics[c], truth.camera_from_reference[c].Apply(x), &px));
    if (rng != nullptr) px += Eigen::Vector2d(noise(*rng), noise(*rng));
    out.push_back({name, truth.names[c], px});
  }
  return out;
}

// Two parallel pinhole cameras f = 1000 px, B = 200 mm, a point on the left axis at Z: the
// disparity's sigma is sqrt(2) s, so sigma_Z = Z^2 sqrt(2) s / (f B) exactly to first order (the
// linearisation at the true point is the formula's own: 1e-9 is rounding, the floor 2 %).
TEST(TriangulateTest, RectifiedPairHasTheTextbookDepthSigma) {
  Intrinsics pinhole = testing::SyntheticCamera();
  pinhole.fx_px = pinhole.fy_px = 1000;
  pinhole.distortion = {};
  const RigCalibration rig = ExactRig({pinhole, pinhole}, {Pose{}, testing::CameraAt(200, 0)}, 0.3);
  for (double z : {500.0, 1000.0, 2000.0, 5000.0}) {
    const StatusOr<AxisPrecision> p = PrecisionOnAxis(rig, z);
    ASSERT_TRUE(p.ok()) << p.status().message();
    const double expected = z * z * std::sqrt(2.0) * 0.3 / (1000 * 200);
    EXPECT_NEAR(p->observation_sigma_mm(2), expected, 1e-9 * expected) << z;
    EXPECT_EQ(p->calibration_sigma_mm.norm(), 0.0);
  }
}

// Observation part: one rig (the truth), 2000 noisy pixel sets of each point: the spread of each
// coordinate within 3 standard errors (1 / sqrt(2 * 1999): 4.7 %) of the reported sigma.
// Calibration part: the Monte Carlo's rigs (testing::TwoCameraScene, calibrated from 0.3 px corners)
// triangulating exact pixels, against the RMS of their reported calibration sigmas, within 3
// standard errors of M trials (at M = 450, the 10 %); the same for a 300 mm length.
TEST(TriangulateTest, BothPartsOfThePointsSigmaMatchMonteCarlo) {
  const testing::RigScene scene = testing::TwoCameraScene();
  const RigCalibration truth = ExactRig(scene.cameras, scene.camera_from_reference, 0.3);
  const std::vector<Eigen::Vector3d> points = {{0, 0, 500}, {0, 0, 1000}, {0, 0, 2000}, {0, 0, 5000}};
  std::mt19937_64 rng = MakeRng("triangulate_observation");
  for (const Eigen::Vector3d& x : points) {
    const int n = 2000;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
    Eigen::Vector3d reported = Eigen::Vector3d::Zero();
    for (int m = 0; m < n; ++m) {
      const Triangulation t = Triangulate(truth, Observe(truth, "p", x, 0.3, &rng)).value();
      const Eigen::Vector3d e = t.points[0].position_mm - x;
      sum += e, sum_sq += e.cwiseProduct(e);
      reported = t.points[0].observation_covariance.diagonal().cwiseSqrt();
    }
    const Eigen::Vector3d spread = ((sum_sq - sum.cwiseProduct(sum) / n) / (n - 1)).cwiseSqrt();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(spread(i) / reported(i), 1.0, 3 / std::sqrt(2.0 * (n - 1))) << x(2) << " " << i;
  }
  const int trials = testing::kSanitized ? 40 : 450;
  const double tolerance = 3 / std::sqrt(2.0 * (trials - 1));
  const std::vector<RigCalibration> rigs = testing::RigMonteCarlo(scene, trials, 0.3, {}, "triangulate_calibration");
  std::vector<RigObservation> exact;
  for (size_t p = 0; p < points.size(); ++p) {
    for (const RigObservation& o : Observe(truth, "p" + std::to_string(p), points[p], 0, nullptr)) exact.push_back(o);
  }
  for (const RigObservation& o : Observe(truth, "a", {-150, 0, 1000}, 0, nullptr)) exact.push_back(o);
  for (const RigObservation& o : Observe(truth, "b", {150, 0, 1000}, 0, nullptr)) exact.push_back(o);
  const size_t n_points = points.size();
  std::vector<Eigen::Vector3d> sum(n_points, Eigen::Vector3d::Zero()), sum_sq = sum, variance = sum;
  double length_sum = 0, length_sq = 0, length_variance = 0;
  for (const RigCalibration& rig : rigs) {
    const Triangulation t = Triangulate(rig, exact).value();
    for (size_t p = 0; p < n_points; ++p) {
      const Eigen::Vector3d e = t.points[p].position_mm - points[p];
      sum[p] += e, sum_sq[p] += e.cwiseProduct(e);
      variance[p] += t.points[p].calibration_covariance.diagonal();
    }
    const MeasuredLength l = LengthBetween(t, "a", "b").value();
    length_sum += l.length_mm - 300, length_sq += (l.length_mm - 300) * (l.length_mm - 300);
    length_variance += l.calibration_sigma_mm * l.calibration_sigma_mm;
  }
  const double m = trials;
  for (size_t p = 0; p < n_points; ++p) {
    const Eigen::Vector3d spread = ((sum_sq[p] - sum[p].cwiseProduct(sum[p]) / m) / (m - 1)).cwiseSqrt();
    const Eigen::Vector3d reported = (variance[p] / m).cwiseSqrt();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(spread(i) / reported(i), 1.0, tolerance) << points[p](2) << " " << i;
    std::printf("z %.0f mm: calibration spread / sigma %.3f %.3f %.3f (sigma_z %.4f mm)\n", points[p](2), spread(0) / reported(0),
                spread(1) / reported(1), spread(2) / reported(2), reported(2));
  }
  const double length_spread = std::sqrt((length_sq - length_sum * length_sum / m) / (m - 1));
  EXPECT_NEAR(length_spread / std::sqrt(length_variance / m), 1.0, tolerance);
  std::printf("300 mm length: calibration spread / sigma %.3f (sigma %.4f mm)\n", length_spread / std::sqrt(length_variance / m),
              std::sqrt(length_variance / m));
}

TEST(TriangulateTest, BadObservationsAreNamed) {
  const testing::RigScene scene = testing::TwoCameraScene();
  const RigCalibration truth = ExactRig(scene.cameras, scene.camera_from_reference, 0.3);
  std::vector<RigObservation> one = {{"p", "cam0", {640, 480}}};
  EXPECT_NE(Triangulate(truth, one).status().message().find("point p: seen by 1 camera"), std::string::npos);
  one.push_back({"p", "nope", {600, 480}});
  EXPECT_NE(Triangulate(truth, one).status().message().find("the rig has no camera 'nope'"), std::string::npos);
  one[1].camera = "cam0";
  EXPECT_NE(Triangulate(truth, one).status().message().find("camera cam0 twice"), std::string::npos);
}

}  // namespace
}  // namespace p4pcal
