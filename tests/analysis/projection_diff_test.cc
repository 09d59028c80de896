// SPDX-License-Identifier: Apache-2.0
// Projection diff of two calibrations (analysis/projection_diff.h): the acceptance cases
// on the real chessboard set, and the method against constructed cases with known answers.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/projection_diff_report.h"
#include "calibration_scenes.h"
#include "test_scenes.h"

namespace p4pcal {
namespace {

struct Halves {
  Calibration odd, even, all;
};

const Halves& RealHalves() {
  static const Halves halves = [] {
    const PlanarTarget board = testing::Grid(9, 6, 25);
    const std::vector<CalibrationView> views = testing::RealViews(board);
    std::vector<CalibrationView> odd, even;
    for (size_t v = 0; v < views.size(); ++v) (v % 2 == 0 ? odd : even).push_back(views[v]);
    return Halves{Calibrate(board, 640, 480, odd).value(), Calibrate(board, 640, 480, even).value(),
                  Calibrate(board, 640, 480, views).value()};
  }();
  return halves;
}

const std::string kOpenCvResult =
    std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left/opencv_left_intrinsics.yml";

// The real set split into its odd and even views: two independent calibrations of one lens,
// consistent within their uncertainty at infinity and at 300 mm. For a consistent pair each
// cell's difference in sigma is chi-distributed with 2 degrees of freedom, 95 % below 2.45: the
// measured 95th percentiles (2.5 at infinity, 1.3 at 300 mm) are that; the limit is 3.
TEST(ProjectionDiff, HalvesOfTheRealSetAreConsistent) {
  const Halves& h = RealHalves();
  const Eigen::MatrixXd odd_covariance = h.odd.ParameterCovariance(), even_covariance = h.even.ParameterCovariance();
  for (double range : {0.0, 300.0}) {
    ProjectionDiffOptions options;
    options.range_mm = range;
    const ProjectionDiff d =
        DiffProjections(h.odd.camera, &odd_covariance, h.even.camera, &even_covariance, options).value();
    EXPECT_TRUE(d.with_uncertainty);
    EXPECT_TRUE(d.consistent) << d.summary;
    EXPECT_EQ(d.maps.size(), range > 0 ? 2u : 1u);
    EXPECT_EQ(d.summary.rfind("consistent within uncertainty", 0), 0u) << d.summary;
  }
}

// The same calibration with fx changed by 0.5 % (2.7 px, 7 of its sigmas): not consistent. A
// focal length is a scale no rotation takes out: the difference grows from the centre outward.
TEST(ProjectionDiff, FocalLengthChangedByHalfAPercentIsNotConsistent) {
  const Calibration& c = RealHalves().all;
  const Eigen::MatrixXd covariance = c.ParameterCovariance();
  Intrinsics changed = c.camera;
  changed.fx_px *= 1.005;
  const ProjectionDiff d = DiffProjections(c.camera, &covariance, changed, &covariance).value();
  EXPECT_FALSE(d.consistent) << d.summary;
  EXPECT_GT(d.maps.front().sigmas_p95, 3.0);
  EXPECT_NE(d.summary.find("differ beyond their uncertainty"), std::string::npos) << d.summary;
  // About 0.005 (x - cx) at the edges: 0.005 * 342 = 1.7 px at the left edge.
  EXPECT_NEAR(d.maps.front().max_px, 0.005 * c.camera.cx_px, 0.3);
}

// Known answers for a pinhole camera at infinity: B = A differs by nothing; B with both focal
// lengths 1 % longer differs by exactly 0.01 (p - c) (the best rotation is the identity, by
// symmetry about the principal point: to 1e-6 px, the Gauss-Newton's convergence, and the fitted
// rotation is the identity to 1e-9). Without covariances the summary says the significance is
// unknown.
TEST(ProjectionDiff, KnownAnswersForAPinholeCamera) {
  Intrinsics a;
  a.fx_px = a.fy_px = 800;
  a.cx_px = 319.5;
  a.cy_px = 239.5;
  a.width_px = 640;
  a.height_px = 480;
  ProjectionDiff d = DiffProjections(a, nullptr, a, nullptr).value();
  EXPECT_LT(d.maps.front().max_px, 1e-6);
  EXPECT_NE(d.summary.find("no covariance in either calibration: the significance is unknown"), std::string::npos);
  Intrinsics longer = a;
  longer.fx_px = longer.fy_px = 808;
  d = DiffProjections(a, nullptr, longer, nullptr).value();
  const ProjectionDiffMap& m = d.maps.front();
  for (size_t i = 0; i < m.pixels_px.size(); ++i) {
    const Eigen::Vector2d expected = 0.01 * (m.pixels_px[i] - Eigen::Vector2d(a.cx_px, a.cy_px));
    EXPECT_LT((m.difference_px[i] - expected).norm(), 1e-6) << i;
  }
  EXPECT_LT((m.b_from_a_rotation - Eigen::Matrix3d::Identity()).norm(), 1e-9);
}

// An equidistant lens (kb4 with zero coefficients), 1280 x 960 at f = 300 px, and opencv5 on the
// same core with k1 = -0.4, which folds back at r = 0.91 (42 deg off the axis).
Intrinsics EquidistantLens() {
  Intrinsics c;
  c.lens = LensModel::kKannalaBrandt;
  c.fx_px = c.fy_px = 300;
  c.cx_px = 639.5;
  c.cy_px = 479.5;
  c.width_px = 1280;
  c.height_px = 960;
  return c;
}
Intrinsics FoldingLens() {
  Intrinsics c = EquidistantLens();
  c.lens = LensModel::kBrownConrady;
  c.distortion = {-0.4, 0, 0, 0, 0};
  return c;
}

// Issue 30: the diff of a fisheye's kb4 fit and an opencv5 fit printed "2.6e+21 px ... 3e12 sigma":
// beyond the radius where the opencv5 polynomial folds back (k1 = -0.4: r (1 - 0.4 r^2) turns at
// r = 0.91, 42 deg off the axis) its pixel is no projection. Such cells are left out, as
// visibility leaves such points out; the cells inside the fold still compare.
TEST(ProjectionDiff, CellsWhereAModelFoldsBackAreLeftOut) {
  const Intrinsics fisheye = EquidistantLens(), folding = FoldingLens();
  const ProjectionDiff d = DiffProjections(fisheye, nullptr, folding, nullptr).value();
  const ProjectionDiffMap& m = d.maps.front();
  int left_out = 0, compared = 0;
  for (size_t i = 0; i < m.pixels_px.size(); ++i) {
    const bool seen = m.difference_px[i].allFinite();
    (seen ? compared : left_out) += 1;
    // Inside the fold the two differ by tens of px (at 42 deg: f theta = 220 px from the centre
    // against f tan(theta) (1 - 0.4 tan^2 theta) = 182 px); a projection is no farther off than
    // the image's diagonal (1600 px), where a folded one was 1e21 px off.
    if (seen) {
      EXPECT_LT(m.difference_px[i].norm(), 1600) << m.pixels_px[i].transpose();
    }
  }
  EXPECT_GT(left_out, 0);
  EXPECT_GT(compared, 0);
  EXPECT_LT(m.max_px, 1600) << d.summary;
}

// Issue 30: diff --grid 1000x1000 --range 500 --svg ran 60-70 s and wrote a 292 MB SVG, each map
// a linear scale that one corner cell dominated. The figure is drawn on at most 128 x 96 cells
// (the CSV keeps all), on a log scale with contours at 0.1, 0.2, 0.5, 1 px, and keys the cells
// with no projection.
TEST(ProjectionDiff, TheFigureIsBoundedAndLogScaled) {
  const Intrinsics fisheye = EquidistantLens(), folding = FoldingLens();
  ProjectionDiffOptions options;
  options.cols = 400;
  options.rows = 300;
  const ProjectionDiff d = DiffProjections(fisheye, nullptr, folding, nullptr, options).value();
  const std::string svg = ProjectionDiffSvg(d, fisheye.width_px, fisheye.height_px, "a.yaml", "b.yaml");
  size_t rects = 0;
  for (size_t at = svg.find("<rect"); at != std::string::npos; at = svg.find("<rect", at + 1)) ++rects;
  EXPECT_LE(rects, 128u * 96u + 200u);  // the cells, and the colourbar's and legend's few
  EXPECT_LT(svg.size(), 4u << 20) << svg.size();
  for (const char* label : {">0.1 px<", ">0.2 px<", ">0.5 px<", ">1 px<", "no projection (outside a model's range)"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  // The CSV keeps every cell.
  const std::string csv = ProjectionDiffCsv(d);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 400 * 300);
}

// OpenCV's own published result for the real set (left_intrinsics.yml from Debian's opencv-doc,
// CALIB_FIX_ASPECT_RATIO, no covariance) against p4pcal's opencv5: judged by p4pcal's uncertainty
// alone, and said so. Measured: 1.4 px median at infinity, 13 px at most in the bottom-left corner
// (where neither calibration has data: their k3 differ, 0.24 against 0.10), beyond 3 sigma of
// p4pcal's uncertainty over more than 5 % of the image: they differ.
TEST(ProjectionDiff, OpenCvsPublishedResultIsReported) {
  const Calibration& c = RealHalves().all;
  const Eigen::MatrixXd covariance = c.ParameterCovariance();
  const Intrinsics opencv = LoadCameraFile(kOpenCvResult).value();
  const ProjectionDiff d = DiffProjections(c.camera, &covariance, opencv, nullptr).value();
  EXPECT_TRUE(d.with_uncertainty);
  EXPECT_FALSE(d.consistent) << d.summary;
  EXPECT_NE(d.summary.find("no covariance in B: A's uncertainty alone is used"), std::string::npos) << d.summary;
  // The other way round, the same words for A.
  const ProjectionDiff swapped = DiffProjections(opencv, nullptr, c.camera, &covariance).value();
  EXPECT_NE(swapped.summary.find("no covariance in A: B's uncertainty alone is used"), std::string::npos) << swapped.summary;
  EXPECT_GT(d.maps.front().median_px, 0.1);
  EXPECT_LT(d.maps.front().median_px, 5.0);
}

TEST(ProjectionDiff, BadInputIsAnErrorNamingIt) {
  const Calibration& c = RealHalves().all;
  Intrinsics other = c.camera;
  other.width_px = 1280;
  EXPECT_NE(DiffProjections(c.camera, nullptr, other, nullptr).status().message().find("different image sizes"),
            std::string::npos);
  ProjectionDiffOptions bad;
  bad.cols = 1;
  EXPECT_FALSE(DiffProjections(c.camera, nullptr, c.camera, nullptr, bad).ok());
  bad = {};
  bad.range_mm = -1;
  EXPECT_NE(DiffProjections(c.camera, nullptr, c.camera, nullptr, bad).status().message().find("range"), std::string::npos);
}

}  // namespace
}  // namespace p4pcal
