// SPDX-License-Identifier: Apache-2.0
#include "vision/marker_decode.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "p4pcal/base/coded_target.h"

namespace p4pcal::internal {
bool SampleBilinear(const cv::Mat& gray, double x, double y, double* value) {
  if (!(x >= 0 && y >= 0 && x <= gray.cols - 1.001 && y <= gray.rows - 1.001)) return false;
  const int i = static_cast<int>(x), j = static_cast<int>(y);
  const double a = x - i, b = y - j;
  const uchar* r0 = gray.ptr<uchar>(j);
  const uchar* r1 = gray.ptr<uchar>(j + 1);
  *value = (1 - a) * (1 - b) * r0[i] + a * (1 - b) * r0[i + 1] + (1 - a) * b * r1[i] + a * b * r1[i + 1];
  return true;
}

namespace {

// The mean grey level over the central half of the cell at (u, v) (cell units, the marker's
// top-left corner at (0, 0)), through h; false when part of it is outside the image.
bool CellMean(const cv::Mat& gray, const cv::Matx33d& h, double u, double v, double* mean) {
  double sum = 0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      const cv::Vec3d p = h * cv::Vec3d(u + 0.25 + 0.25 * a, v + 0.25 + 0.25 * b, 1.0);
      double value = 0;
      if (!SampleBilinear(gray, p[0] / p[2], p[1] / p[2], &value)) return false;
      sum += value;
    }
  }
  *mean = sum / 9;
  return true;
}

}  // namespace

bool MarkerCodebook::Light(int marker, int row, int col) const {
  const int b = border_bits;
  if (row < b || col < b || row >= b + bits || col >= b + bits) return false;
  return marker_bits[marker].at<uchar>(row - b, col - b) != 0;
}

StatusOr<MarkerCodebook> LoadCodebook(const PlanarTarget& target) {
  StatusOr<MarkerDictionary> d = FindMarkerDictionary(target.dictionary);
  if (!d.ok()) return d.status();
  MarkerCodebook codes;
  codes.dictionary = cv::aruco::getPredefinedDictionary(d->opencv_id);
  codes.bits = codes.dictionary->markerSize;
  codes.border_bits = target.marker_border_bits;
  const double cell_mm = target.marker_mm / codes.cells();
  const double surround_mm = target.type == TargetType::kAprilGrid ? target.tag_spacing_ratio * target.marker_mm
                                                                   : (target.spacing_mm - target.marker_mm) / 2;
  codes.surround_cells = std::min(0.5, surround_mm / cell_mm / 2);
  for (const TargetMarker& m : target.markers) {
    if (m.id < 0 || m.id >= codes.dictionary->bytesList.rows) return Status::Error("marker id " + std::to_string(m.id) + " is not in " + target.dictionary);
    codes.marker_bits.push_back(cv::aruco::Dictionary::getBitsFromByteList(codes.dictionary->bytesList.rowRange(m.id, m.id + 1), codes.bits));
  }
  return codes;
}

bool DecodesAs(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad, const MarkerCodebook& codes, int marker,
               std::array<cv::Point2f, 4>* out) {
  const int n = codes.cells();
  const std::array<cv::Point2f, 4> unit = {cv::Point2f(0, 0), cv::Point2f(n, 0), cv::Point2f(n, n), cv::Point2f(0, n)};
  const cv::Matx33d h(cv::getPerspectiveTransform(unit.data(), quad.data()));
  std::vector<double> mean(n * n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if (!CellMean(gray, h, c, r, &mean[r * n + c])) return false;
    }
  }
  // The light surround: one sample per border cell of each side, outside the marker.
  double light = 0;
  int count = 0;
  const double o = codes.surround_cells;
  for (int k = 1; k + 1 < n; ++k) {
    for (const cv::Point2d& p : {cv::Point2d(k, -o - 0.5), cv::Point2d(k, n + o - 0.5), cv::Point2d(-o - 0.5, k), cv::Point2d(n + o - 0.5, k)}) {
      double v = 0;
      if (!CellMean(gray, h, p.x, p.y, &v)) return false;
      light += v;
      ++count;
    }
  }
  light /= count;
  double dark = 0;
  int dark_cells = 0;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if (!codes.Light(marker, r, c)) {
        dark += mean[r * n + c];
        ++dark_cells;
      }
    }
  }
  dark /= dark_cells;
  if (!(light - dark >= 10)) return false;
  const double threshold = (light + dark) / 2;
  int wrong = 0;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const bool border = r < codes.border_bits || c < codes.border_bits || r >= n - codes.border_bits || c >= n - codes.border_bits;
      const bool light_cell = mean[r * n + c] > threshold;
      if (border && light_cell) return false;
      if (!border && light_cell != codes.Light(marker, r, c)) ++wrong;
    }
  }
  if (wrong > codes.bits * codes.bits / 10) return false;
  *out = quad;
  return true;
}

}  // namespace p4pcal::internal
