// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/design.h"

#include <gtest/gtest.h>

#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/design_file.h"

namespace p4pcal {
namespace {

TEST(Design, SeedDesignIsTables1And2) {
  const SystemDesign d = SeedDesign();
  EXPECT_DOUBLE_EQ(d.camera.fx_px, 35.0 / 0.0055);
  EXPECT_DOUBLE_EQ(d.camera.fy_px, 35.0 / 0.0055);
  EXPECT_EQ(d.camera.cx_px, 1024.5);
  EXPECT_EQ(d.camera.cy_px, 1024.5);
  EXPECT_EQ(d.camera.width_px, 4096);
  EXPECT_EQ(d.camera.height_px, 4096);
  EXPECT_EQ(d.target.type, TargetType::kSquare);
  EXPECT_EQ(d.target.points_mm[0], Eigen::Vector2d(-225, -225));
  EXPECT_EQ(d.translation_mm, Eigen::Vector3d(100, 100, 2000));
  ASSERT_EQ(d.attitudes.size(), 9u);
  EXPECT_DOUBLE_EQ(d.attitudes[5].azimuth_rad, RadFromDeg(30));
  EXPECT_DOUBLE_EQ(d.attitudes[6].pitch_rad, RadFromDeg(-5));
  EXPECT_DOUBLE_EQ(d.attitudes[7].roll_rad, RadFromDeg(-5));
  EXPECT_EQ(d.errors.image_noise_px, 0.3);
  EXPECT_EQ(d.errors.distortion_percent, 0.1);
  EXPECT_EQ(d.errors.principal_point_px, Eigen::Vector2d(10, 10));
  EXPECT_EQ(d.errors.focal_length_percent, 1);
  EXPECT_EQ(d.errors.target_points_mm, 0.1);
  EXPECT_EQ(d.estimators.size(), 2u);
}

TEST(Design, BuiltInTextIsTheShippedFile) {
  const StatusOr<std::string> file = ReadFile(P4PCAL_SOURCE_DIR "/data/zhu2018_table1.yaml");
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_EQ(*file, SeedDesignYaml());
  EXPECT_TRUE(LoadSystemDesign(P4PCAL_SOURCE_DIR "/data/zhu2018_table1.yaml").ok());
}

TEST(Design, GridsPointsAndPixelFocalLengths) {
  const StatusOr<SystemDesign> d = ParseSystemDesign(R"(
camera: {fx_px: 2000, fy_px: 2010, principal_point_px: [640, 480], resolution_px: [1280, 960],
         distortion: [-0.1, 0.01, 0, 0, 0]}
target: {type: acircles, cols: 4, rows: 11, pitch_mm: 20, centered: false}
nominal: {translation_mm: [0, 0, 800], attitudes_deg: [[0, 10, 0]]}
errors: {image_noise_px: 0.1, principal_point_px: 3}
estimators: [closed_form]
)", "t.yaml");
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->camera.fy_px, 2010);
  EXPECT_EQ(d->camera.distortion.k1, -0.1);
  EXPECT_EQ(d->target.size(), 44);
  EXPECT_EQ(d->target.points_mm[4], Eigen::Vector2d(20, 20));
  EXPECT_EQ(d->errors.principal_point_px, Eigen::Vector2d(3, 3));
  EXPECT_EQ(d->errors.target_points_mm, 0.0);
  EXPECT_EQ(d->estimators, std::vector<Estimator>{Estimator::kClosedForm});

  const StatusOr<SystemDesign> points = ParseSystemDesign(R"(
camera: {focal_length_mm: 16, pixel_size_um: 3.45, principal_point_px: [1224, 1024], resolution_px: [2448, 2048]}
target: {type: points, points_mm: [[0, 0], [300, 0], [300, 200], [0, 200], [150, 100]]}
nominal: {translation_mm: [0, 0, 1500], attitudes_deg: [[0, 0, 0]]}
)", "p.yaml");
  ASSERT_TRUE(points.ok()) << points.status().message();
  EXPECT_EQ(points->target.size(), 5);
  EXPECT_DOUBLE_EQ(points->camera.fx_px, 16000 / 3.45);
}

// Each broken design gives one line naming the file and the key.
TEST(Design, ErrorsNameTheKey) {
  const std::string camera =
      "camera: {focal_length_mm: 35, pixel_size_um: 5.5, principal_point_px: [1024, 1024], "
      "resolution_px: [2048, 2048]}\n";
  const std::string target = "target: {type: square, side_mm: 450}\n";
  const std::string nominal = "nominal: {translation_mm: [0, 0, 2000], attitudes_deg: [[0, 0, 0]]}\n";
  const std::pair<std::string, std::string> cases[] = {
      {target + nominal, "camera: missing"},
      {"camera: {focal_length_mm: 35, pixel_size_um: 5.5, principal_point_px: [1024, 1024]}\n" +
           target + nominal,
       "camera.resolution_px: missing"},
      {"camera: {focal_length_mm: abc, pixel_size_um: 5.5, principal_point_px: [1, 1], "
       "resolution_px: [2, 2]}\n" + target + nominal,
       "camera.focal_length_mm: must be a number"},
      {camera + "target: {type: square}\n" + nominal, "target.side_mm: missing"},
      {camera + "target: {type: hexagon}\n" + nominal, "target.type: unknown type 'hexagon'"},
      {camera + target + nominal + "errors: {image_noise_px: -0.3}\n",
       "errors.image_noise_px: must not be negative"},
      {camera + target + nominal + "errors: {imag_noise_px: 0.3}\n", "errors.imag_noise_px: unknown key"},
      {camera + target + nominal + "estimators: [paper, magic]\n",
       "estimators[1]: unknown estimator 'magic'"},
      {camera + target + "nominal: {translation_mm: [0, 0], attitudes_deg: [[0, 0, 0]]}\n",
       "nominal.translation_mm: must be a list of 3 numbers"},
      {camera + target + "nominal: {translation_mm: [0, 0, 1], attitudes_deg: [[0, 95, 0]]}\n",
       "nominal.attitudes_deg[0]: pitch must be within"},
      {camera + target + nominal + "oops: [\n", "d.yaml: line"},
  };
  for (const auto& [text, expected] : cases) {
    const StatusOr<SystemDesign> d = ParseSystemDesign(text, "d.yaml");
    ASSERT_FALSE(d.ok()) << expected;
    EXPECT_NE(d.status().message().find(expected), std::string::npos)
        << "got: " << d.status().message() << "\nexpected: " << expected;
    EXPECT_EQ(d.status().message().find('\n'), std::string::npos);
  }
}

TEST(Design, MissingFileIsNamed) {
  const StatusOr<SystemDesign> d = LoadSystemDesign("/nonexistent/design.yaml");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("/nonexistent/design.yaml"), std::string::npos);
}

}  // namespace
}  // namespace p4pcal
