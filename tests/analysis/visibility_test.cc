// SPDX-License-Identifier: Apache-2.0
// A design's visibility (issue 19): budgets and simulations of the points a camera sees at each
// nominal pose, a listed subset, or the whole target as before.
#include "p4pcal/analysis/visibility.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/formats/design_file.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

bool Contains(const Status& s, const std::string& text) { return s.message().find(text) != std::string::npos; }

// A pinhole 1000 x 800 px camera, f = 1000 px, principal point at the image centre.
Intrinsics Pinhole() {
  Intrinsics camera;
  camera.fx_px = camera.fy_px = 1000;
  camera.cx_px = 499.5;
  camera.cy_px = 399.5;
  camera.width_px = 1000;
  camera.height_px = 800;
  return camera;
}

// The 11 x 8 inner corners of a board of 50 mm squares (centred, X in [-250, 250] mm) 1 m in front
// of the camera and 310 mm to its right, so that its right columns leave the image (X + 310 > 500
// mm, no point within 10 mm of an edge): the points seen follow from u = f X / Z + cx alone.
struct Scene {
  Intrinsics camera = Pinhole();
  PlanarTarget target = testing::Grid(11, 8, 50.0);
  Pose pose = Pose::FromAttitude(Attitude::FromDegrees(0, 0, 0), Eigen::Vector3d(310, 20, 1000));
  // The ids imaging within [-0.5 + margin, size - 0.5 - margin] by the pinhole formula.
  std::vector<int> Expected(double margin_px) const {
    std::vector<int> ids;
    for (int i = 0; i < target.size(); ++i) {
      const Eigen::Vector2d x = target.points_mm[i] + pose.translation_mm.head<2>();
      const double u = 1000 * x(0) / 1000 + 499.5, v = 1000 * x(1) / 1000 + 399.5;
      if (u >= -0.5 + margin_px && v >= -0.5 + margin_px && u <= 999.5 - margin_px && v <= 799.5 - margin_px) {
        ids.push_back(i);
      }
    }
    return ids;
  }
};

TEST(Visibility, SpecsRoundTripAndBadSpecsAreNamed) {
  for (const std::string spec : {"all", "in_image", "in_image:12.5", "points:0-11,24,30-35"}) {
    StatusOr<Visibility> v = Visibility::Parse(spec);
    ASSERT_TRUE(v.ok()) << spec << ": " << v.status().message();
    EXPECT_EQ(v->Spec(), spec);
  }
  EXPECT_EQ(Visibility::Parse("points:3,1-2").value().point_ids, (std::vector<int>{3, 1, 2}));
  EXPECT_EQ(FormatPointIds({0, 1, 2, 5, 7, 8}), "0-2,5,7-8");
  for (const std::string spec : {"", "some", "all:3", "in_image:-1", "in_image:x", "in_image:inf", "points:",
                                 "points:3-1", "points:1,,2", "points:-4", "points:1-2-3", "points:99999999999"}) {
    StatusOr<Visibility> v = Visibility::Parse(spec);
    EXPECT_FALSE(v.ok()) << spec;
    if (!v.ok()) EXPECT_TRUE(Contains(v.status(), "'")) << v.status().message();
  }
  std::string many = "points:0-9999";
  for (int i = 0; i < 1000; ++i) many += ",0-9999";
  EXPECT_TRUE(Contains(Visibility::Parse(many).status(), "more than 10000 point ids"));
  Visibility twice = Visibility::Parse("points:0-5,3").value();
  EXPECT_TRUE(Contains(twice.Validate(testing::Grid(4, 4, 10)), "point id 3 is given twice"));
  EXPECT_TRUE(Contains(Visibility::Parse("points:16").value().Validate(testing::Grid(4, 4, 10)),
                       "point id 16 is not on the target"));
}

TEST(Visibility, InImageTakesThePointsThePinholeFormulaPutsInsideTheImage) {
  const Scene scene;
  Visibility v = Visibility::Parse("in_image").value();
  for (double margin : {0.0, 10.0, 60.0}) {
    v.margin_px = margin;
    StatusOr<VisibleTarget> seen = VisibleTargetAt(v, scene.camera, scene.target, scene.pose);
    ASSERT_TRUE(seen.ok()) << seen.status().message();
    const std::vector<int> expected = scene.Expected(margin);
    ASSERT_LT(expected.size(), static_cast<size_t>(scene.target.size()));  // the scene is partial
    ASSERT_GE(expected.size(), 4u);
    EXPECT_EQ(seen->point_ids, expected) << margin;
    ASSERT_EQ(seen->target.size(), static_cast<int>(expected.size()));
    for (size_t j = 0; j < expected.size(); ++j) EXPECT_EQ(seen->target.points_mm[j], scene.target.points_mm[expected[j]]);
  }
  // all: the first point outside is named; points: a listed one outside is named, the rest taken.
  const Status all = VisibleTargetAt(Visibility{}, scene.camera, scene.target, scene.pose).status();
  const int first_outside = [&] {
    const std::vector<int> in = scene.Expected(0);
    for (int i = 0;; ++i) {
      if (i >= static_cast<int>(in.size()) || in[i] != i) return i;
    }
  }();
  EXPECT_TRUE(Contains(all, "target point " + std::to_string(first_outside + 1) + " (id " +
                                std::to_string(first_outside) + ") images at"))
      << all.message();
  EXPECT_TRUE(Contains(all, "outside the 1000x800 image")) << all.message();
  const std::vector<int> in = scene.Expected(0);
  Visibility listed = Visibility::Parse("points:" + FormatPointIds({in[3], in[0], in[1], in[2], in.back()})).value();
  EXPECT_EQ(VisibleTargetAt(listed, scene.camera, scene.target, scene.pose).value().point_ids,
            (std::vector<int>{in[0], in[1], in[2], in[3], in.back()}));
  listed.point_ids.push_back(first_outside);
  EXPECT_TRUE(Contains(VisibleTargetAt(listed, scene.camera, scene.target, scene.pose).status(),
                       "(id " + std::to_string(first_outside) + ")"));
  // Too few seen to determine a pose: said, with the count.
  v.margin_px = 0;
  const Pose away = Pose::FromAttitude(Attitude::FromDegrees(0, 0, 0), Eigen::Vector3d(-740, 0, 1000));  // X >= 240: one column
  const Status few = VisibleTargetAt(v, scene.camera, scene.target, away).status();
  EXPECT_TRUE(Contains(few, "of 88 target points are seen in the 1000x800 image")) << few.message();
  EXPECT_TRUE(Contains(few, "cannot determine a pose")) << few.message();
}

// A point behind the camera is not seen, whatever its formula's pixel; nor is one beyond the radius
// where the distortion folds back (k1 = -0.5: r_d = r (1 - r^2 / 2) peaks at r = sqrt(2/3), so the
// point at r = 1.2 has r_d = 0.336, inside the image, though the lens cannot put it there).
TEST(Visibility, BehindTheCameraAndBeyondTheFoldAreNotSeen) {
  Intrinsics camera = Pinhole();
  camera.distortion.k1 = -0.5;
  std::vector<Eigen::Vector2d> points = {{-100, -100}, {100, -100}, {100, 100}, {-100, 100}, {1200, 0}};
  const PlanarTarget target = MakePointsTarget(points).value();
  const Pose fronto = Pose::FromAttitude(Attitude::FromDegrees(0, 0, 0), Eigen::Vector3d(0, 0, 1000));
  ASSERT_NEAR(PixelFromNormalized(camera, Eigen::Vector2d(1.2, 0))(0), 1000 * 0.336 + 499.5, 1e-9);
  const Visibility in_image = Visibility::Parse("in_image").value();
  EXPECT_EQ(VisibleTargetAt(in_image, camera, target, fronto).value().point_ids, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_FALSE(VisibleTargetAt(Visibility{}, camera, target, fronto).ok());
  // Behind: the camera 100 mm from the target's plane and turned 80 deg about Y looks along the
  // plane; a point 1000 mm to one side is behind it (depth 100 - 1000 sin 80 < 0), yet its pixel
  // by the formula, x / z, is inside the image: the points 1000 and 2000 mm to the other side, in
  // front, image at the same angle from the axis.
  camera.distortion = {};
  const Pose turned = Pose::FromAttitude(Attitude::FromDegrees(0, 0, 80), Eigen::Vector3d(0, 0, 100));
  const double side = turned.Apply(Eigen::Vector3d(1000, 0, 0))(2) < 0 ? 1.0 : -1.0;
  const PlanarTarget behind = MakePointsTarget({{-side * 1000, -100}, {-side * 1000, 100}, {-side * 2000, -100},
                                                {-side * 2000, 100}, {side * 1000, 0}}).value();
  const Eigen::Vector3d x_behind = turned.Apply(Eigen::Vector3d(side * 1000, 0, 0));
  ASSERT_LT(x_behind(2), 0);
  const Eigen::Vector2d formula = PixelFromNormalized(camera, x_behind.head<2>() / x_behind(2));
  ASSERT_TRUE(formula(0) > 0 && formula(0) < 999 && formula(1) > 0 && formula(1) < 799) << formula.transpose();
  const StatusOr<VisibleTarget> seen = VisibleTargetAt(in_image, camera, behind, turned);
  ASSERT_TRUE(seen.ok()) << seen.status().message();
  EXPECT_EQ(seen->point_ids, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(Contains(VisibleTargetAt(Visibility{}, camera, behind, turned).status(), "is behind the camera"));
}

SystemDesign PartialDesign() {
  const Scene scene;
  SystemDesign design;
  design.camera = scene.camera;
  design.target = scene.target;
  design.translation_mm = scene.pose.translation_mm;
  design.attitudes = {Attitude::FromDegrees(0, 0, 0), Attitude::FromDegrees(10, 20, -15)};
  design.visibility = Visibility::Parse("in_image:5").value();
  design.errors.image_noise_px = 0.3;
  design.estimators = {Estimator::kRefined};
  return design;
}

// The budget of a partly seen board is the budget of the points seen: its image-noise row is the
// standard deviations of ceres::Covariance on those points alone (covariance_test ties the two),
// and Monte Carlo of the same points agrees (4000 trials: a standard deviation's standard error
// is 1/sqrt(2 * 4000) = 1.1 %, so 5 % is 4.5 standard errors).
TEST(Visibility, BudgetAndSimulationAreOfThePointsSeen) {
  const SystemDesign design = PartialDesign();
  const std::vector<Budget> budgets = ComputeDesignBudgets(design).value();
  ASSERT_EQ(budgets.size(), 2u);
  for (size_t a = 0; a < budgets.size(); ++a) {
    const Pose pose = Pose::FromAttitude(design.attitudes[a], design.translation_mm);
    const VisibleTarget seen = VisibleTargetAt(design.visibility, design.camera, design.target, pose).value();
    EXPECT_EQ(budgets[a].point_ids, seen.point_ids);
    EXPECT_EQ(budgets[a].n_points, seen.target.size());
    EXPECT_EQ(budgets[a].target_points, 88);
    ASSERT_LT(seen.target.size(), 88);
    const PoseCovariance cov =
        ComputePoseCovariance(design.camera, seen.target, testing::Pixels(design.camera, pose, seen.target), pose, 0.3)
            .value();
    const Vector6d& row = budgets[a].term(BudgetSource::kImageNoise).first_order;
    for (int q = 0; q < 6; ++q) EXPECT_NEAR(row(q), cov.Sigmas()(q), 1e-9 * cov.Sigmas()(q)) << q;
  }
  SimulateOptions options;
  options.trials = 4000;
  options.sources = {BudgetSource::kImageNoise};
  const std::vector<SimulationRow> rows = Simulate(design, options).value();
  ASSERT_EQ(rows.size(), 2u);
  for (size_t a = 0; a < rows.size(); ++a) {
    EXPECT_EQ(rows[a].point_ids, budgets[a].point_ids);
    EXPECT_EQ(rows[a].failures, 0);
    for (int q = 0; q < 6; ++q) EXPECT_NEAR(rows[a].std_dev(q) / rows[a].predicted(q), 1.0, 0.05) << a << " " << q;
  }
  // The whole board, as before: the first point outside the image is named with its attitude.
  SystemDesign whole = design;
  whole.visibility = Visibility{};
  EXPECT_TRUE(Contains(ComputeDesignBudgets(whole).status(), "attitude 1 of 2 (refined): target point"));
  EXPECT_TRUE(Contains(Simulate(whole, options).status(), "attitude 1 of the design: target point"));
}

TEST(Visibility, DesignFilesTakeTheKeyAndNameItsErrors) {
  const std::string head = "camera: {fx_px: 1000, fy_px: 1000, principal_point_px: [499.5, 399.5], "
                           "resolution_px: [1000, 800]}\n"
                           "target: {type: checkerboard, cols: 11, rows: 8, pitch_mm: 50}\n"
                           "nominal: {translation_mm: [310, 20, 1000], attitudes_deg: [[0, 0, 0]]}\n";
  StatusOr<SystemDesign> design = ParseSystemDesign(head + "visibility: in_image:5\n", "d.yaml");
  ASSERT_TRUE(design.ok()) << design.status().message();
  EXPECT_EQ(design->visibility.Spec(), "in_image:5");
  EXPECT_EQ(ComputeDesignBudgets(*design).value().front().point_ids, Scene().Expected(5));
  EXPECT_EQ(ParseSystemDesign(head, "d.yaml").value().visibility.mode, Visibility::Mode::kAll);
  EXPECT_TRUE(Contains(ParseSystemDesign(head + "visibility: points:0-88\n", "d.yaml").status(),
                       "d.yaml: visibility: point id 88 is not on the target"));
  EXPECT_TRUE(Contains(ParseSystemDesign(head + "visibility: [1, 2]\n", "d.yaml").status(), "d.yaml: visibility: must be"));
  EXPECT_TRUE(Contains(ParseSystemDesign(head + "visibility: sometimes\n", "d.yaml").status(),
                       "d.yaml: visibility: 'sometimes': expected all, in_image"));
}

}  // namespace
}  // namespace p4pcal
