// SPDX-License-Identifier: Apache-2.0
// Coded targets (issue 19): ChArUco and AprilGrid layouts against OpenCV's and Kalibr's
// definitions, their specs and files, and detection on the real frames in data/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "p4pcal/base/coded_target.h"
#include "p4pcal/base/target.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "test_cli.h"

namespace p4pcal {
namespace {

std::string Data(const std::string& file) { return std::string(P4PCAL_SOURCE_DIR) + "/data/" + file; }

TEST(CodedTarget, DictionaryTableIsOpenCvs) {
  ASSERT_EQ(MarkerDictionaries().size(), 21u);  // OpenCV 4.6's PREDEFINED_DICTIONARY_NAME
  for (const MarkerDictionary& d : MarkerDictionaries()) {
    const cv::Ptr<cv::aruco::Dictionary> cv_dict = cv::aruco::getPredefinedDictionary(d.opencv_id);
    EXPECT_EQ(cv_dict->markerSize, d.bits) << d.name;
    EXPECT_EQ(cv_dict->bytesList.rows, d.size) << d.name;
  }
  EXPECT_EQ(cv::aruco::DICT_6X6_250, FindMarkerDictionary("DICT_6X6_250")->opencv_id);
  EXPECT_EQ(cv::aruco::DICT_APRILTAG_36h11, FindMarkerDictionary("apriltag_36h11")->opencv_id);
  EXPECT_EQ(cv::aruco::DICT_ARUCO_ORIGINAL, FindMarkerDictionary("DICT_ARUCO_ORIGINAL")->opencv_id);
  const StatusOr<MarkerDictionary> bad = FindMarkerDictionary("DICT_6X6_251");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("DICT_6X6_251"), std::string::npos);
}

// The default layout is OpenCV 4.6's own board: the same corners, markers and ids, for odd and
// even numbers of rows.
TEST(CodedTarget, CharucoLayoutIsOpenCv46s) {
  for (const auto& [x, y] : {std::pair{5, 7}, std::pair{6, 8}, std::pair{3, 4}, std::pair{8, 5}}) {
    const cv::Ptr<cv::aruco::CharucoBoard> board =
        cv::aruco::CharucoBoard::create(x, y, 40.f, 25.f, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_5X5_100));
    StatusOr<PlanarTarget> t = MakeCharucoTarget(x, y, 40, 25, "DICT_5X5_100");
    ASSERT_TRUE(t.ok()) << t.status().message();
    ASSERT_EQ(t->size(), static_cast<int>(board->chessboardCorners.size()));
    for (int i = 0; i < t->size(); ++i) {
      EXPECT_NEAR(t->points_mm[i](0), board->chessboardCorners[i].x, 1e-4) << i;
      EXPECT_NEAR(t->points_mm[i](1), board->chessboardCorners[i].y, 1e-4) << i;
    }
    ASSERT_EQ(t->markers.size(), board->objPoints.size());
    for (size_t m = 0; m < t->markers.size(); ++m) {
      EXPECT_EQ(t->markers[m].id, board->ids[m]);
      for (int k = 0; k < 4; ++k) {
        EXPECT_NEAR(t->markers[m].corners_mm[k](0), board->objPoints[m][k].x, 1e-4) << m << " " << k;
        EXPECT_NEAR(t->markers[m].corners_mm[k](1), board->objPoints[m][k].y, 1e-4) << m << " " << k;
      }
    }
  }
}

// The legacy layout (OpenCV before 4.6, setLegacyPattern(true) in 4.7+): the square at the
// bottom-left is dark, counted from the bottom row; for an odd row count that is the default board.
TEST(CodedTarget, CharucoLegacyLayout) {
  const PlanarTarget odd_default = *MakeCharucoTarget(5, 7, 40, 20, "DICT_6X6_250");
  const PlanarTarget odd_legacy = *MakeCharucoTarget(5, 7, 40, 20, "DICT_6X6_250", CharucoLayout::kLegacy);
  ASSERT_EQ(odd_default.markers.size(), odd_legacy.markers.size());
  for (size_t m = 0; m < odd_default.markers.size(); ++m) {
    EXPECT_EQ(odd_default.markers[m].corners_mm[0], odd_legacy.markers[m].corners_mm[0]);
  }
  const PlanarTarget even = *MakeCharucoTarget(4, 6, 10, 7, "DICT_4X4_50", CharucoLayout::kLegacy);
  const PlanarTarget even_new = *MakeCharucoTarget(4, 6, 10, 7, "DICT_4X4_50");
  // Square (col, row) from the top holds a marker where (5 - row) % 2 != col % 2 (legacy) or
  // row % 2 != col % 2 (4.6): marker 0 in the top-left square against the second square.
  ASSERT_EQ(even.markers.size(), 12u);
  EXPECT_EQ(MarkerGridPosition(even, 0), (std::pair{0, 0}));
  EXPECT_EQ(MarkerGridPosition(even_new, 0), (std::pair{1, 0}));
  EXPECT_EQ(MarkerGridPosition(even, 11), (std::pair{3, 5}));  // ... and the bottom-right square
  EXPECT_EQ(MarkerGridPosition(even_new, 11), (std::pair{2, 5}));
  for (size_t m = 0; m < even.markers.size(); ++m) {
    const auto [col, row] = MarkerGridPosition(even, static_cast<int>(m));
    EXPECT_NE((5 - row) % 2, col % 2) << m;
  }
  EXPECT_EQ(even.points_mm, even_new.points_mm);  // the corners do not move
}

// Kalibr's numbering: point (row r, col c) of the 2C x 2R grid is at
// ((c / 2) (1 + s) t + (c % 2) t, (r / 2) (1 + s) t + (r % 2) t).
TEST(CodedTarget, AprilGridIsKalibrs) {
  const double tag = 88, ratio = 0.3;
  const PlanarTarget t = *MakeAprilGridTarget(6, 5, tag, ratio);
  ASSERT_EQ(t.size(), 4 * 30);
  ASSERT_EQ(t.markers.size(), 30u);
  EXPECT_EQ(t.points_mm[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(t.points_mm[1], Eigen::Vector2d(tag, 0));
  EXPECT_NEAR(t.points_mm[2](0), tag * (1 + ratio), 1e-12);
  EXPECT_NEAR(t.points_mm[12](1), tag, 1e-12);  // row 1 of 12 points a row
  // Tag 7 (col 1, row 1): base 4 * 6 * 1 + 2 * 1 = 26; its lower-left corner is point 26, its
  // upper-right point 26 + 12 + 1 = 39. The marker image is turned 180 degrees: its drawn
  // top-left is the lower-right corner (27), top-right the lower-left (26).
  const TargetMarker& m = t.markers[7];
  EXPECT_EQ(m.id, 7);
  EXPECT_EQ(m.corners_mm[0], t.points_mm[27]);
  EXPECT_EQ(m.corners_mm[1], t.points_mm[26]);
  EXPECT_EQ(m.corners_mm[2], t.points_mm[38]);
  EXPECT_EQ(m.corners_mm[3], t.points_mm[39]);
}

TEST(CodedTarget, SpecsAndTheirErrors) {
  StatusOr<PlanarTarget> c = ParseTargetSpec("charuco:5x7:40:20:DICT_6X6_250");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->type, TargetType::kCharuco);
  EXPECT_EQ(c->size(), 24);
  EXPECT_FALSE(c->legacy_layout);
  EXPECT_TRUE(ParseTargetSpec("charuco:6x8:30:22:DICT_4X4_50:legacy")->legacy_layout);
  StatusOr<PlanarTarget> a = ParseTargetSpec("aprilgrid:6x6:88:0.3");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->size(), 144);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"charuco:5x7:40:20:DICT_6X6_999", "unknown marker dictionary 'DICT_6X6_999'"},
      {"charuco:5x7:20:40:DICT_6X6_250", "must be smaller than its squares"},
      {"charuco:20x20:40:20:DICT_4X4_50", "200 markers, DICT_4X4_50 only 50"},
      {"charuco:5x7:40:20", "expected charuco:COLSxROWS"},
      {"charuco:5x7:40:20:DICT_6X6_250:new", "unknown ChArUco layout 'new'"},
      {"aprilgrid:30x30:10:0.3", "900 tags, tag36h11 only 587"},
      {"aprilgrid:6x6:88", "expected aprilgrid:COLSxROWS:TAG_MM:SPACING_RATIO"},
      {"aprilgrid:6x6:88:-1", "SPACING_RATIO '-1'"},
  };
  for (const auto& [spec, message] : bad) {
    StatusOr<PlanarTarget> t = ParseTargetSpec(spec);
    ASSERT_FALSE(t.ok()) << spec;
    EXPECT_NE(t.status().message().find(message), std::string::npos) << spec << ": " << t.status().message();
    EXPECT_NE(t.status().message().find(spec), std::string::npos) << t.status().message();
  }
}

std::string WriteFile(const std::string& name, const std::string& text) {
  static const std::filesystem::path dir = testing::TempDir("coded_target_test");
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(CodedTarget, KalibrTargetFiles) {
  StatusOr<PlanarTarget> a = ParseTargetSpec(WriteFile("april.yaml",
      "target_type: 'aprilgrid' #gridtype\ntagCols: 6\ntagRows: 6\ntagSize: 0.088\ntagSpacing: 0.3\n"));
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->type, TargetType::kAprilGrid);
  EXPECT_NEAR(a->marker_mm, 88, 1e-9);
  EXPECT_NEAR(a->points_mm[2](0), 88 * 1.3, 1e-9);
  StatusOr<PlanarTarget> b = ParseTargetSpec(WriteFile("checker.yaml",
      "target_type: 'checkerboard'\ntargetCols: 6\ntargetRows: 7\nrowSpacingMeters: 0.06\ncolSpacingMeters: 0.06\n"));
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(b->type, TargetType::kCheckerboard);
  EXPECT_EQ(b->size(), 42);
  EXPECT_NEAR(b->spacing_mm, 60, 1e-9);
  StatusOr<PlanarTarget> c = ParseTargetSpec(WriteFile("circles.yaml",
      "target_type: 'circlegrid'\ntargetCols: 4\ntargetRows: 11\nspacingMeters: 0.02\nasymmetricGrid: True\n"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->type, TargetType::kAsymmetricCircles);
  const std::string missing = WriteFile("missing.yaml", "target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSpacing: 0.3\n");
  StatusOr<PlanarTarget> m = ParseTargetSpec(missing);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find(missing + ": tagSize: missing"), std::string::npos) << m.status().message();
  StatusOr<PlanarTarget> typo = ParseTargetSpec(WriteFile("typo.yaml",
      "target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSize: 0.08\ntagSpacing: 0.3\ntagSpace: 1\n"));
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.status().message().find("tagSpace: unknown key"), std::string::npos) << typo.status().message();
  StatusOr<PlanarTarget> kind = ParseTargetSpec(WriteFile("kind.yaml", "target_type: charuco\n"));
  ASSERT_FALSE(kind.ok());
  EXPECT_NE(kind.status().message().find("target_type: 'charuco' is not a Kalibr target type"), std::string::npos);
}

// OpenCV 4.6's ChArUco corners, as a user of its aruco module gets them: detectMarkers, then
// interpolateCornersCharuco (its default: a local homography per marker, 2 markers per corner).
std::map<int, cv::Point2f> OpenCvCharuco(const cv::Mat& gray) {
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250);
  const cv::Ptr<cv::aruco::CharucoBoard> board = cv::aruco::CharucoBoard::create(5, 7, 40.f, 20.f, dict);
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray, dict, corners, ids);
  std::vector<cv::Point2f> charuco;
  std::vector<int> charuco_ids;
  if (!ids.empty()) cv::aruco::interpolateCornersCharuco(corners, ids, gray, board, charuco, charuco_ids);
  // OpenCV 4.6 adds (0.5, 0.5) to cornerSubPix's result (charuco.cpp,
  // _selectAndRefineChessboardCorners: "adjust sub-pixel coordinates"): its ChArUco corners are
  // half a pixel right and down of the convention of cornerSubPix, findChessboardCorners and
  // calibrateCamera, which p4pcal's points keep (docs/conventions.md). Taken out here.
  std::map<int, cv::Point2f> out;
  for (size_t i = 0; i < charuco_ids.size(); ++i) out[charuco_ids[i]] = charuco[i] - cv::Point2f(0.5f, 0.5f);
  return out;
}

// Issue 19, section 4: at least OpenCV's corners on each tutorial image (24, 24 and 16 on the
// occluded one), every common one within 0.5 px of OpenCV's (both refine to sub-pixel by
// cornerSubPix on the same image; 0.5 px is the bound, a quarter of the 2-3 px windows).
TEST(CodedDetectReal, CharucoTutorialImages) {
  const PlanarTarget t = *ParseTargetSpec("charuco:5x7:40:20:DICT_6X6_250");
  for (const auto& [file, expected] : {std::pair{"img_00.jpg", 24}, std::pair{"img_01.jpg", 24},
                                      std::pair{"chocclusion_original.jpg", 16}}) {
    const cv::Mat gray = cv::imread(Data("charuco-5x7-tutorial/") + file, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << file;
    const std::map<int, cv::Point2f> opencv = OpenCvCharuco(gray);
    EXPECT_EQ(static_cast<int>(opencv.size()), expected) << file << ": OpenCV's own count";
    const Detection d = DetectTarget(gray, t);
    ASSERT_EQ(d.status, DetectionStatus::kOk) << file << ": " << d.message;
    EXPECT_GE(static_cast<int>(d.ids.size()), expected) << file << ": " << d.message;
    EXPECT_TRUE(std::is_sorted(d.ids.begin(), d.ids.end()));
    int common = 0;
    for (size_t k = 0; k < d.ids.size(); ++k) {
      const auto it = opencv.find(d.ids[k]);
      if (it == opencv.end()) continue;
      ++common;
      EXPECT_LT(std::hypot(d.pixels[k](0) - it->second.x, d.pixels[k](1) - it->second.y), 0.5) << file << " corner " << d.ids[k];
    }
    EXPECT_EQ(common, expected) << file;
  }
}

// Issue 19, section 4: all 36 tags (144 corners) on the real AprilGrid frames, where OpenCV's
// aruco finds 26 and 29-30; the 16-bit fisheye frame read as a file.
TEST(CodedDetectReal, AprilGridFrames) {
  const PlanarTarget t = *ParseTargetSpec("aprilgrid:6x6:88:0.3");
  for (const std::string file : {"EuRoC.png", "TUM_VI.png"}) {
    const Detection d = DetectTargetInFile(Data("aprilgrid-6x6-frames/") + file, t);
    ASSERT_EQ(d.status, DetectionStatus::kOk) << file << ": " << d.message;
    EXPECT_EQ(d.markers_found, 36) << file << ": " << d.message;
    EXPECT_EQ(d.ids.size(), 144u) << file << ": " << d.message;
  }
}

}  // namespace
}  // namespace p4pcal
