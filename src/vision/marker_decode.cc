// SPDX-License-Identifier: Apache-2.0
#include "vision/marker_decode.h"

#include <algorithm>
#include <cmath>
#include <vector>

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
    const int light = cv::countNonZero(codes.marker_bits.back());
    codes.fewest_light_bits = codes.marker_bits.size() == 1 ? light : std::min(codes.fewest_light_bits, light);
  }
  return codes;
}

namespace {

using Quad = std::array<cv::Point2f, 4>;

// The mean grey level of every cell of the marker at `quad` (row-major, border included), and of
// its light surround: one sample per border cell of each side, outside the marker. False when
// part of either is outside the image.
bool ReadCells(const cv::Mat& gray, const Quad& quad, const MarkerCodebook& codes, std::vector<double>* mean,
               double* light) {
  const int n = codes.cells();
  const Quad unit = {cv::Point2f(0, 0), cv::Point2f(n, 0), cv::Point2f(n, n), cv::Point2f(0, n)};
  const cv::Matx33d h(cv::getPerspectiveTransform(unit.data(), quad.data()));
  mean->assign(n * n, 0.0);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if (!CellMean(gray, h, c, r, &(*mean)[r * n + c])) return false;
    }
  }
  double sum = 0;
  int count = 0;
  const double o = codes.surround_cells;
  for (int k = 1; k + 1 < n; ++k) {
    for (const cv::Point2d& p : {cv::Point2d(k, -o - 0.5), cv::Point2d(k, n + o - 0.5), cv::Point2d(-o - 0.5, k), cv::Point2d(n + o - 0.5, k)}) {
      double v = 0;
      if (!CellMean(gray, h, p.x, p.y, &v)) return false;
      sum += v;
      ++count;
    }
  }
  *light = sum / count;
  return true;
}

bool Border(const MarkerCodebook& codes, int r, int c) {
  const int b = codes.border_bits, n = codes.cells();
  return r < b || c < b || r >= n - b || c >= n - b;
}

// The data cells of `marker` that the cells' means read against `threshold` get wrong; -1 when a
// border cell reads light.
int WrongCells(const MarkerCodebook& codes, int marker, const std::vector<double>& mean, double threshold) {
  const int n = codes.cells();
  int wrong = 0;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const bool light_cell = mean[r * n + c] > threshold;
      if (Border(codes, r, c)) {
        if (light_cell) return -1;
      } else if (light_cell != codes.Light(marker, r, c)) {
        ++wrong;
      }
    }
  }
  return wrong;
}

int MaxWrongCells(const MarkerCodebook& codes) { return codes.bits * codes.bits / 10; }

// The mean of the border cells' means (and their count).
double BorderMean(const MarkerCodebook& codes, const std::vector<double>& mean, int* count = nullptr) {
  const int n = codes.cells();
  double sum = 0;
  int cells = 0;
  for (int k = 0; k < n * n; ++k) {
    if (!Border(codes, k / n, k % n)) continue;
    sum += mean[k];
    ++cells;
  }
  if (count != nullptr) *count = cells;
  return sum / cells;
}

}  // namespace

bool DecodesAs(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad, const MarkerCodebook& codes, int marker,
               std::array<cv::Point2f, 4>* out) {
  std::vector<double> mean;
  double light = 0;
  if (!ReadCells(gray, quad, codes, &mean, &light)) return false;
  const int n = codes.cells();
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
  const int wrong = WrongCells(codes, marker, mean, (light + dark) / 2);
  if (wrong < 0 || wrong > MaxWrongCells(codes)) return false;
  *out = quad;
  return true;
}

bool MayBeAMarker(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad, const MarkerCodebook& codes) {
  std::vector<double> mean;
  double light = 0;
  if (!ReadCells(gray, quad, codes, &mean, &light)) return false;
  const int n = codes.cells();
  int border_cells = 0;
  const double dark = BorderMean(codes, mean, &border_cells);
  if (!(light - dark >= 10)) return false;
  int light_border = 0, light_data = 0;
  for (int k = 0; k < n * n; ++k) {
    const bool light_cell = mean[k] > (light + dark) / 2;
    (Border(codes, k / n, k % n) ? light_border : light_data) += light_cell;
  }
  return 4 * light_border <= border_cells && light_data >= codes.fewest_light_bits - MaxWrongCells(codes);
}

int IdentifyMarker(const cv::Mat& gray, const std::array<cv::Point2f, 4>& quad, const MarkerCodebook& codes,
                   std::array<cv::Point2f, 4>* out) {
  const int n = codes.cells();
  int best = -1, best_wrong = n * n, second_wrong = n * n;
  Quad best_quad;
  // Rotations only: a marker seen from its printed side keeps its winding in the image (OpenCV's
  // quads are ordered as the markers' corners run), and a dictionary's distances hold between
  // rotations, not between mirror images.
  for (int start = 0; start < 4; ++start) {
    const Quad q = {quad[start], quad[(start + 1) % 4], quad[(start + 2) % 4], quad[(start + 3) % 4]};
    std::vector<double> mean;
    double light = 0;
    if (!ReadCells(gray, q, codes, &mean, &light)) return -1;
    const double dark = BorderMean(codes, mean);  // every marker's border is dark
    if (!(light - dark >= 10)) return -1;
    for (size_t m = 0; m < codes.marker_bits.size(); ++m) {
      const int wrong = WrongCells(codes, static_cast<int>(m), mean, (light + dark) / 2);
      if (wrong < 0) break;  // a light border cell: no marker in this reading
      if (wrong < best_wrong) {
        second_wrong = best_wrong;
        best_wrong = wrong;
        best = static_cast<int>(m);
        best_quad = q;
      } else if (wrong < second_wrong) {
        second_wrong = wrong;
      }
    }
  }
  // One reading within the tolerance and every other one beyond it (a dictionary's codes, in
  // every rotation, are further apart than twice the tolerance); then the test every marker at a
  // predicted place passes.
  if (best < 0 || best_wrong > MaxWrongCells(codes) || second_wrong <= MaxWrongCells(codes)) return -1;
  return DecodesAs(gray, best_quad, codes, best, out) ? best : -1;
}

}  // namespace p4pcal::internal
