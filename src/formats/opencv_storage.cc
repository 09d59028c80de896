// SPDX-License-Identifier: Apache-2.0
// The matrices of an OpenCV FileStorage camera file (opencv_storage.h).
#include "formats/opencv_storage.h"

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/eigen.hpp>

#include "formats/yaml_sections.h"

namespace p4pcal::internal {

cv::Mat MatOf(const Eigen::MatrixXd& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

// An !!opencv-matrix of at most `max_elements`, its size checked before OpenCV allocates it (a
// malformed `rows` once asked for 48 GB).
Status ReadMatrix(const cv::FileStorage& fs, const std::string& key, long long max_elements, const std::string& source,
                  cv::Mat* out) {
  const cv::FileNode node = fs[key];
  if (!node.isMap()) return Error(source, key, "must be an !!opencv-matrix (rows, cols, dt, data)");
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!rows.isInt() || !cols.isInt()) return Error(source, key, "rows and cols must be integers");
  const long long r = static_cast<int>(rows), c = static_cast<int>(cols);
  if (r < 1 || c < 1 || r * c > max_elements) {
    return Error(source, key, "must have 1 to " + std::to_string(max_elements) + " elements");
  }
  if (!data.isSeq() || static_cast<long long>(data.size()) != r * c) {
    return Error(source, key, "data must hold rows x cols = " + std::to_string(r * c) + " numbers");
  }
  node >> *out;
  if (out->empty()) return Error(source, key, "cannot be read as a matrix");
  return Status::Ok();
}

namespace {

// The square covariance at `key` over n parameters (`name(i)` names the i-th in errors): n x n,
// finite, no negative variance, and symmetric. A covariance inverted from badly conditioned normal
// equations (opencv8's 12 x 12: condition about 1e8) differs from its transpose by about 1e-8 of its
// largest entry where it was not symmetrised; 1e-6 admits such rounding from any writer and refuses
// a matrix that is not a covariance (an asymmetry of that size is a wrong entry, not rounding), and
// what is read is symmetrised.
StatusOr<Eigen::MatrixXd> ReadCovariance(const cv::FileStorage& fs, const std::string& key, int n, const std::string& source,
                                         const std::function<std::string(int)>& name) {
  cv::Mat c;
  if (Status s = ReadMatrix(fs, key, static_cast<long long>(n) * n, source, &c); !s.ok()) return s;
  if (c.rows != n || c.cols != n) {
    return Error(source, key, "must be " + std::to_string(n) + "x" + std::to_string(n) + " (one row per parameter)");
  }
  c.convertTo(c, CV_64F);
  Eigen::MatrixXd read(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) read(i, j) = c.at<double>(i, j);
  }
  if (!read.allFinite()) return Error(source, key, "must be finite");
  for (int i = 0; i < n; ++i) {
    if (read(i, i) < 0) return Error(source, key, "negative variance of " + name(i));
  }
  if ((read - read.transpose()).cwiseAbs().maxCoeff() > 1e-6 * read.cwiseAbs().maxCoeff()) {
    return Error(source, key, "must be symmetric");
  }
  return Eigen::MatrixXd(0.5 * (read + read.transpose()));
}

}  // namespace

// The calibration record of a p4pcal calibrate file, when it has `intrinsics_covariance`.
Status ReadCalibrationInfo(const cv::FileStorage& fs, const std::string& source,
                           std::optional<CameraCalibrationInfo>* out) {
  if (fs["intrinsics_covariance"].empty()) return Status::Ok();
  CameraCalibrationInfo info;
  const cv::FileNode names = fs["intrinsics_names"];
  if (!names.isSeq()) return Error(source, "intrinsics_names", "missing or not a sequence of names");
  for (const cv::FileNode& name : names) {
    if (!name.isString()) return Error(source, "intrinsics_names", "every entry must be a name");
    const std::string text = name.string();
    if (IntrinsicParameterIndex(text) < 0) {
      return Error(source, "intrinsics_names", "unknown parameter '" + text + "'");
    }
    for (const std::string& seen : info.intrinsics_names) {
      if (seen == text) return Error(source, "intrinsics_names", "'" + text + "' appears twice");
    }
    info.intrinsics_names.push_back(text);
  }
  StatusOr<Eigen::MatrixXd> c = ReadCovariance(fs, "intrinsics_covariance", static_cast<int>(info.intrinsics_names.size()), source,
                                               [&](int i) { return info.intrinsics_names[i] + " (intrinsics_names)"; });
  if (!c.ok()) return c.status();
  info.intrinsics_covariance = *std::move(c);
  if (!fs["model"].empty() && fs["model"].isString()) info.model = fs["model"].string();
  if (!fs["avg_reprojection_error"].empty()) info.avg_reprojection_error_px = static_cast<double>(fs["avg_reprojection_error"]);
  if (!fs["pixel_sigma"].empty()) info.pixel_sigma_px = static_cast<double>(fs["pixel_sigma"]);
  if (!fs["n_views"].empty()) info.n_views = static_cast<int>(fs["n_views"]);
  if (!fs["n_points"].empty()) info.n_points = static_cast<int>(fs["n_points"]);
  *out = std::move(info);
  return Status::Ok();
}

// A splined lens (model: splined): its grid by mrcal's name and its knots (camera.h order).
Status ReadSplined(const cv::FileStorage& fs, const std::string& source, Intrinsics* camera) {
  if (!fs["splined_model"].isString()) return Error(source, "splined_model", "missing (mrcal's LENSMODEL_SPLINED_... name)");
  StatusOr<SplinedModel> model = SplinedModel::Parse(fs["splined_model"].string());
  if (!model.ok()) return Error(source, "splined_model", model.status().message());
  cv::Mat knots;
  if (Status s = ReadMatrix(fs, "splined_knots", model->NumParameters() - 4, source, &knots); !s.ok()) return s;
  knots.convertTo(knots, CV_64F);
  camera->lens = LensModel::kSplined;
  camera->spline = std::make_shared<const SplineSurface>(SplineSurface{*model, std::vector<double>(knots.begin<double>(), knots.end<double>())});
  return Status::Ok();
}

// A splined lens's `splined_knots_covariance`, beside the calibration record (which it needs).
Status ReadKnotsCovariance(const cv::FileStorage& fs, const std::string& source, const Intrinsics& camera,
                           std::optional<CameraCalibrationInfo>* info) {
  if (fs["splined_knots_covariance"].empty()) return Status::Ok();
  if (!camera.spline) return Error(source, "splined_knots_covariance", "given for a lens that is not splined");
  if (!*info) return Error(source, "splined_knots_covariance", "given without intrinsics_covariance");
  StatusOr<Eigen::MatrixXd> c = ReadCovariance(fs, "splined_knots_covariance", static_cast<int>(camera.spline->knots.size()),
                                               source, [](int i) { return "knot parameter " + std::to_string(i); });
  if (!c.ok()) return c.status();
  (*info)->knots_covariance = *std::move(c);
  return Status::Ok();
}

namespace {

// `node` written into `out` as it is (under `name`, or as a sequence's element when empty).
void CopyNode(const cv::FileNode& node, const std::string& name, cv::FileStorage& out) {
  if (!name.empty()) out << name;
  if (node.isMap() && !node["dt"].empty() && !node["data"].empty()) {
    cv::Mat m;
    node >> m;
    out << m;
  } else if (node.isMap() || node.isSeq()) {
    out << (node.isMap() ? "{" : "[");
    for (const cv::FileNode& child : node) CopyNode(child, node.isMap() ? child.name() : "", out);
    out << (node.isMap() ? "}" : "]");
  } else if (node.isInt()) {
    out << static_cast<int>(node);
  } else if (node.isReal()) {
    out << static_cast<double>(node);
  } else {
    out << static_cast<std::string>(node);
  }
}

}  // namespace

StatusOr<std::string> MapAsFileText(const std::string& text, const std::string& source, const std::string& key) {
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    const cv::FileNode node = fs[key];
    if (!fs.isOpened() || node.empty() || !node.isMap()) return Status::Error(source + ": no camera '" + key + "'");
    cv::FileStorage out(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    for (const cv::FileNode& child : node) CopyNode(child, child.name(), out);
    return out.releaseAndGetString();
  } catch (const cv::Exception& e) {
    return Status::Error(source + ": not an OpenCV FileStorage file (" + e.msg + ")");
  }
}

}  // namespace p4pcal::internal
