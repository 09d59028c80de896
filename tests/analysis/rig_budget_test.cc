// SPDX-License-Identifier: Apache-2.0
// A rig's point budget before it is built (rig_budget.h): each source against the rectified
// pair's closed forms, all together against Monte Carlo, and the design file's rig: section.
#include "p4pcal/analysis/rig_budget.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "p4pcal/formats/design_file.h"

namespace p4pcal {
namespace {

// A 1280 x 960 pinhole camera with f = 1000 px (5.5 mm at 5.5 um), the second camera 200 mm to its
// right (rig.baseline_mm), and the errors and rig keys given.
std::string Design(const std::string& errors, const std::string& rig) {
  return "camera:\n  focal_length_mm: 5.5\n  pixel_size_um: [5.5, 5.5]\n  principal_point_px: [640, 480]\n"
         "  resolution_px: [1280, 960]\n  distortion: [0, 0, 0, 0, 0]\n"
         "target:\n  type: square\n  side_mm: 100\n"
         "nominal:\n  translation_mm: [0, 0, 1000]\n  attitudes_deg: [[0, 0, 0]]\n"
         "errors:\n" + errors + "rig:\n  baseline_mm: 200\n  points_mm: [[0, 0, 500], [0, 0, 1000], [0, 0, 2000]]\n" + rig;
}

std::vector<RigPointBudget> BudgetOf(const std::string& text) {
  StatusOr<SystemDesign> design = ParseSystemDesign(text, "test.yaml");
  EXPECT_TRUE(design.ok()) << design.status().message();
  StatusOr<std::vector<RigPointBudget>> budget = ComputeRigBudget(*design);
  EXPECT_TRUE(budget.ok()) << budget.status().message();
  return budget.value();
}

// The rectified pair on the reference axis (x = 0) at depth Z, f = 1000 px, B = 200 mm, disparity
// d = f B / Z: Z = f B / d, so a disparity error e moves Z by Z^2 e / (f B). Image noise sigma per
// coordinate in both images: e has sigma sqrt(2) sigma. A principal point error sigma_c in each
// camera: the same. The right camera's rotation vector y component (about the reference origin,
// as camera_from_reference's rotation acts) by theta moves u_R by f theta: Z^2 theta / B. Its
// translation: x by t moves u_R by f t / Z (Z t / B), z by t moves Z by t. First-order exact: to
// rounding (1e-9 relative).
TEST(RigBudgetTest, EachSourceIsTheRectifiedPairsClosedForm) {
  const double f = 1000, b = 200, sigma = 0.3, theta = 0.01 * M_PI / 180, t = 0.05;
  const std::vector<RigPointBudget> noise = BudgetOf(Design("  image_noise_px: 0.3\n", ""));
  const std::vector<RigPointBudget> centre = BudgetOf(Design("  image_noise_px: 0.3\n  principal_point_px: [0.3, 0.3]\n", ""));
  const std::vector<RigPointBudget> rotation =
      BudgetOf(Design("  image_noise_px: 0.3\n", "  calibration:\n    rotation_deg: 0.01\n"));
  const std::vector<RigPointBudget> translation =
      BudgetOf(Design("  image_noise_px: 0.3\n", "  calibration:\n    translation_mm: 0.05\n"));
  ASSERT_EQ(noise.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const double z = noise[i].point_mm(2);
    const double disparity = z * z * std::sqrt(2.0) * sigma / (f * b);
    EXPECT_NEAR(std::sqrt(noise[i].image_noise(2, 2)), disparity, 1e-9 * disparity) << z;
    EXPECT_NEAR(noise[i].intrinsics.norm() + noise[i].extrinsics.norm(), 0.0, 1e-12);
    EXPECT_NEAR(std::sqrt(centre[i].intrinsics(2, 2)), disparity, 1e-9 * disparity) << z;
    EXPECT_NEAR(std::sqrt(rotation[i].extrinsics(2, 2)), z * z * theta / b, 1e-9 * z * z * theta / b) << z;
    const double moved = std::hypot(z * t / b, t);
    EXPECT_NEAR(std::sqrt(translation[i].extrinsics(2, 2)), moved, 1e-9 * moved) << z;
    EXPECT_NEAR((translation[i].Total() - translation[i].image_noise - translation[i].extrinsics).norm(), 0.0, 1e-12);
  }
}

// Every source together on a toed-in pair and an off-axis point: each trial one calibration error
// drawn from the covariance and one set of noisy pixels. The RMS of 40000 trials has a relative
// standard error of 1 / sqrt(2 * 40000) = 0.35 %; 3 of them allowed. The first order's own error (the
// depth's curvature in the disparity, (sigma_z / Z)^2 < 1e-4 here) is far below that.
TEST(RigBudgetTest, MonteCarloConfirmsTheBudget) {
  StatusOr<SystemDesign> design = ParseSystemDesign(
      Design("  image_noise_px: 0.3\n  principal_point_px: [0.5, 0.4]\n  focal_length_percent: 0.1\n",
             "  toe_in_deg: 4\n  calibration:\n    rotation_deg: 0.02\n    translation_mm: 0.1\n"),
      "test.yaml");
  ASSERT_TRUE(design.ok()) << design.status().message();
  design->rig->points_mm.push_back(Eigen::Vector3d(150, -80, 1200));
  const RigCalibration rig = DesignRig(*design).value();
  RigSimulationOptions options;
  options.trials = 40000;
  options.seed = 7;
  options.run.threads = 2;
  StatusOr<std::vector<RigPointSimulation>> rows = SimulateRigBudget(rig, design->rig->points_mm, 0.3, options);
  ASSERT_TRUE(rows.ok()) << rows.status().message();
  const double tolerance = 3 / std::sqrt(2.0 * options.trials);
  for (const RigPointSimulation& r : *rows) {
    EXPECT_EQ(r.trials, options.trials);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(r.rms_mm(k) / r.predicted_sigma_mm(k), 1.0, tolerance) << "point z " << r.point_mm(2) << " axis " << k;
    }
    std::printf("point (%g, %g, %g): Monte Carlo / predicted %.4f %.4f %.4f\n", r.point_mm(0), r.point_mm(1), r.point_mm(2),
                r.rms_mm(0) / r.predicted_sigma_mm(0), r.rms_mm(1) / r.predicted_sigma_mm(1), r.rms_mm(2) / r.predicted_sigma_mm(2));
  }
  // The same numbers on one thread (each trial seeded by its index).
  options.run.threads = 1;
  StatusOr<std::vector<RigPointSimulation>> one = SimulateRigBudget(rig, design->rig->points_mm, 0.3, options);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ((*one)[1].rms_mm, (*rows)[1].rms_mm);
}

// A working point one camera cannot see is named; the rig section's mistakes are named by key.
TEST(RigBudgetTest, BadRigSectionsAreNamed) {
  StatusOr<SystemDesign> behind = ParseSystemDesign(Design("  image_noise_px: 0.3\n", ""), "test.yaml");
  ASSERT_TRUE(behind.ok());
  behind->rig->points_mm = {Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(0, 0, -500)};
  const StatusOr<std::vector<RigPointBudget>> b = ComputeRigBudget(*behind);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.status().message(), "working point 2 (0, 0, -500) mm: seen by 0 of the rig's cameras (in front, in the image): a point needs two");
  const std::string base = Design("  image_noise_px: 0.3\n", "");
  for (const auto& [edit, message] : std::vector<std::pair<std::string, std::string>>{
           {"  cameras: [{name: left, translation_mm: [-100, 0, 0]}]\n", "test.yaml: rig: give the other cameras as cameras"},
           {"  calibration:\n    rotation_deg: -1\n", "test.yaml: rig.calibration.rotation_deg: must not be negative"},
           {"  baseline: 3\n", "test.yaml: rig.baseline: unknown key"}}) {
    const StatusOr<SystemDesign> d = ParseSystemDesign(base + edit, "test.yaml");
    ASSERT_FALSE(d.ok()) << edit;
    EXPECT_EQ(d.status().message().rfind(message, 0), 0u) << d.status().message();
  }
  StatusOr<SystemDesign> no_rig = ParseSystemDesign(base.substr(0, base.find("rig:")), "test.yaml");
  ASSERT_TRUE(no_rig.ok()) << no_rig.status().message();
  EXPECT_FALSE(DesignRig(*no_rig).ok());
}

}  // namespace
}  // namespace p4pcal
