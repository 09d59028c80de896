// `import p4pcal`: thin pybind11 bindings over the public headers. Arrays are numpy float64 in
// and out, shape-checked (a ValueError naming the argument); a failed Status is p4pcal.Error
// with its message; a failed detection is p4pcal.DetectionError with `status` and `reason`; every
// call that can take long releases the GIL. Tables (pose batches, budgets, Monte Carlo,
// calibration views) are the library's own CSV, returned as a list of dicts keyed by its columns
// so that pandas.DataFrame takes them directly.
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <opencv2/core.hpp>

#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/analysis/verdict.h"
#include "p4pcal/analysis/visibility.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/base/version.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/calibration/next_view.h"
#include "p4pcal/estimators/estimator.h"
#include "p4pcal/formats/budget_report.h"
#include "p4pcal/formats/calibration_report.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/design_file.h"
#include "p4pcal/formats/pose_report.h"
#include "p4pcal/formats/simulation_report.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"

namespace py = pybind11;

namespace p4pcal::python {
namespace {

// A failed Status (p4pcal.Error) and a failed detection (p4pcal.DetectionError).
struct StatusError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct DetectionFailure : std::runtime_error {
  DetectionFailure(std::string status_name, std::string why)
      : std::runtime_error(status_name + ": " + why), status(std::move(status_name)), reason(std::move(why)) {}
  std::string status, reason;
};

void Check(const Status& status) {
  if (!status.ok()) throw StatusError(status.message());
}
template <typename T>
T Take(StatusOr<T>&& value) {
  Check(value.status());
  return std::move(value).value();
}

// Runs `f` with the GIL released (p4pcal's work touches no Python object) and returns its value.
template <typename F>
auto WithoutGil(F f) {
  py::gil_scoped_release release;
  return f();
}

// ---- numpy in and out --------------------------------------------------------------------

std::string ShapeText(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) text += (i ? ", " : "") + std::to_string(a.shape(i));
  return text + (a.ndim() == 1 ? ",)" : ")");
}

// A float64 matrix of `rows` x `cols` (-1: any number) from an array-like; a 1-D array counts as
// one row when `rows` is 1 or as one column when `cols` is 1.
Eigen::MatrixXd MatrixArg(const py::handle& object, const char* name, py::ssize_t rows, py::ssize_t cols) {
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  Array a = Array::ensure(object);
  if (!a) throw py::value_error(std::string(name) + ": expected an array of numbers");
  const auto fits = [](py::ssize_t n, py::ssize_t want) { return want < 0 || n == want; };
  py::ssize_t r = 0, c = 0;
  if (a.ndim() == 2) {
    r = a.shape(0);
    c = a.shape(1);
  } else if (a.ndim() == 1 && (rows == 1 || cols == 1)) {
    r = rows == 1 ? 1 : a.shape(0);
    c = rows == 1 ? a.shape(0) : 1;
  }
  if (r == 0 || !fits(r, rows) || !fits(c, cols)) {
    const std::string want = (rows < 0 ? std::string("n") : std::to_string(rows)) + " x " +
                             (cols < 0 ? std::string("m") : std::to_string(cols));
    throw py::value_error(std::string(name) + ": expected an array of " + want + " numbers, got shape " + ShapeText(a));
  }
  Eigen::MatrixXd m(r, c);
  const double* data = a.data();
  for (py::ssize_t i = 0; i < r; ++i) {
    for (py::ssize_t j = 0; j < c; ++j) m(i, j) = data[i * c + j];
  }
  return m;
}

std::vector<Eigen::Vector2d> PixelsArg(const py::handle& object, const char* name) {
  const Eigen::MatrixXd m = MatrixArg(object, name, -1, 2);
  std::vector<Eigen::Vector2d> pixels(m.rows());
  for (Eigen::Index i = 0; i < m.rows(); ++i) pixels[i] = m.row(i).transpose();
  return pixels;
}

py::array_t<double> ToArray(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto out = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = m(i, j);
  }
  return a;
}
py::array_t<double> ToVector(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  auto out = a.mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < v.size(); ++i) out(i) = v(i);
  return a;
}
py::array_t<double> PointsArray(const std::vector<Eigen::Vector2d>& points) {
  Eigen::MatrixXd m(points.size(), 2);
  for (size_t i = 0; i < points.size(); ++i) m.row(i) = points[i].transpose();
  return ToArray(m);
}

// A q-order (rad, mm) covariance in deg and mm, as every output of p4pcal gives it.
Eigen::MatrixXd DegreesCovariance(const Matrix6d& q) {
  Vector6d scale;
  scale << DegFromRad(1.0), DegFromRad(1.0), DegFromRad(1.0), 1.0, 1.0, 1.0;
  return scale.asDiagonal() * q * scale.asDiagonal();
}

// ---- the library's CSV as rows --------------------------------------------------------------

// RFC 4180 fields of each line (CsvField's quoting); `quoted` says which fields were quoted.
std::vector<std::vector<std::pair<std::string, bool>>> SplitCsv(const std::string& text) {
  std::vector<std::vector<std::pair<std::string, bool>>> lines(1);
  std::string field;
  bool quoted = false, in_quotes = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (in_quotes) {
      if (ch == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (ch == '"') {
        in_quotes = false;
      } else {
        field += ch;
      }
    } else if (ch == '"') {
      in_quotes = quoted = true;
    } else if (ch == ',' || ch == '\n') {
      lines.back().emplace_back(std::move(field), quoted);
      field.clear();
      quoted = false;
      if (ch == '\n') lines.emplace_back();
    } else {
      field += ch;
    }
  }
  if (lines.back().empty()) lines.pop_back();
  return lines;
}

std::optional<double> Number(const std::string& text, bool* integer) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') return std::nullopt;
  *integer = text.find_first_not_of("-0123456789") == std::string::npos;
  return value;
}

// One dict per data line, keyed by the header's names. An empty cell is None; a column whose
// every other cell is an unquoted number holds numbers (int when all are integers); "true" and
// "false" are booleans; anything else stays a string.
py::list RowsFromCsv(const std::string& text) {
  const auto lines = SplitCsv(text);
  py::list rows;
  if (lines.empty()) return rows;
  const auto& header = lines.front();
  const size_t n_columns = header.size();
  std::vector<bool> numeric(n_columns, true), integer(n_columns, true), boolean(n_columns, true);
  for (size_t r = 1; r < lines.size(); ++r) {
    for (size_t c = 0; c < n_columns && c < lines[r].size(); ++c) {
      const auto& [cell, quoted] = lines[r][c];
      if (cell.empty()) continue;
      bool is_integer = false;
      if (quoted || !Number(cell, &is_integer)) numeric[c] = false;
      integer[c] = integer[c] && is_integer;
      if (cell != "true" && cell != "false") boolean[c] = false;
    }
  }
  for (size_t r = 1; r < lines.size(); ++r) {
    py::dict row;
    for (size_t c = 0; c < n_columns; ++c) {
      const std::string cell = c < lines[r].size() ? lines[r][c].first : std::string();
      py::str key(header[c].first);
      bool is_integer = false;
      if (cell.empty()) {
        row[key] = py::none();
      } else if (boolean[c]) {
        row[key] = py::bool_(cell == "true");
      } else if (numeric[c] && integer[c]) {
        row[key] = py::int_(std::strtoll(cell.c_str(), nullptr, 10));
      } else if (numeric[c]) {
        row[key] = py::float_(*Number(cell, &is_integer));
      } else {
        row[key] = py::str(cell);
      }
    }
    rows.append(std::move(row));
  }
  return rows;
}

// ---- the bound types ---------------------------------------------------------------------------

struct Camera {
  CameraFile file;

  const Intrinsics& intrinsics() const { return file.camera; }
  std::optional<IntrinsicsCovariance> Covariance() const {
    if (!file.calibration) return std::nullopt;
    return file.calibration->FullCovariance();
  }
};

Camera CameraFromOpenCvLens(const py::object& k, const py::object& dist, const std::pair<int, int>& image_size,
                            bool fisheye) {
  const Eigen::Matrix3d camera_matrix = MatrixArg(k, "K", 3, 3);
  const Eigen::MatrixXd coefficients = MatrixArg(dist, fisheye ? "D" : "dist", 1, -1);
  std::vector<double> d(coefficients.data(), coefficients.data() + coefficients.size());
  const auto [width, height] = image_size;
  if (width <= 0 || height <= 0) {
    throw py::value_error("image_size: expected (width, height) in px, both positive, got (" + std::to_string(width) +
                          ", " + std::to_string(height) + ")");
  }
  return Camera{{Take(fisheye ? IntrinsicsFromOpenCvFisheye(camera_matrix, d, width, height)
                              : IntrinsicsFromOpenCv(camera_matrix, d, width, height)),
                 std::nullopt}};
}

Camera CameraFromOpenCv(const py::object& k, const py::object& dist, const std::pair<int, int>& image_size) {
  return CameraFromOpenCvLens(k, dist, image_size, false);
}

Camera CameraFromOpenCvFisheye(const py::object& k, const py::object& d, const std::pair<int, int>& image_size) {
  return CameraFromOpenCvLens(k, d, image_size, true);
}

struct Target {
  PlanarTarget target;
};

struct Design {
  SystemDesign design;
};

// One image's (or one set of pixels') pose with its uncertainty.
struct PoseResult {
  ImagePose pose;

  bool ok() const { return pose.ok(); }
  void RequireOk() const {
    if (!ok()) throw StatusError(pose.image + ": " + pose.StatusName() + ": " + pose.message);
  }
  Eigen::Vector3d Attitude() const {
    const auto& a = pose.estimate.attitude;
    return {DegFromRad(a.azimuth_rad), DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad)};
  }
  Eigen::Matrix3d Rotation() const { return NearestRotation(pose.estimate.camera_from_target.rotation); }
};

py::object CovarianceOrNone(const PoseResult& r, const Matrix6d& q, bool present) {
  if (!r.ok() || !present) return py::none();
  return ToArray(DegreesCovariance(q));
}

struct CalibrationResult {
  Calibration calibration;
  PlanarTarget target;
  Verdict verdict;
  std::vector<CalibrationView> views;  // as given: next_view rebuilds the calibration's problem from them
  CalibrateOptions options;
};

// The verdict's findings as dicts with the fields of analysis/verdict.h.
py::list FindingsList(const Verdict& verdict) {
  py::list findings;
  for (const Finding& f : verdict.findings) {
    py::dict d;
    d["check"] = f.check;
    d["severity"] = SeverityName(f.severity);
    d["figure"] = f.figure;
    d["threshold"] = f.threshold;
    d["unit"] = f.unit;
    d["option"] = f.option;
    d["summary"] = f.summary;
    d["action"] = f.action;
    findings.append(d);
  }
  return findings;
}

// A projection diff as a dict: the judgement and, per map, its grids as arrays (rows x cols).
py::dict DiffDict(const ProjectionDiff& diff) {
  py::dict out;
  out["consistent"] = diff.consistent;
  out["with_uncertainty"] = diff.with_uncertainty;
  out["summary"] = diff.summary;
  py::list maps;
  for (const ProjectionDiffMap& m : diff.maps) {
    Eigen::MatrixXd dx(m.rows, m.cols), dy(m.rows, m.cols), sigma(m.rows, m.cols), sigmas(m.rows, m.cols);
    for (int i = 0; i < m.rows * m.cols; ++i) {
      dx(i / m.cols, i % m.cols) = m.difference_px[i](0);
      dy(i / m.cols, i % m.cols) = m.difference_px[i](1);
      sigma(i / m.cols, i % m.cols) = m.sigma_px[i];
      sigmas(i / m.cols, i % m.cols) = m.sigmas[i];
    }
    py::dict g;
    g["range_mm"] = m.range_mm;
    g["dx_px"] = ToArray(dx);
    g["dy_px"] = ToArray(dy);
    g["sigma_px"] = ToArray(sigma);
    g["sigmas"] = ToArray(sigmas);
    g["pixels_px"] = PointsArray(m.pixels_px);
    g["median_px"] = m.median_px;
    g["max_px"] = m.max_px;
    g["sigmas_p95"] = m.sigmas_p95;
    maps.append(g);
  }
  out["maps"] = maps;
  return out;
}

py::dict DiffBinding(const Camera& a, const Camera& b, double range_mm, const std::pair<int, int>& grid,
                     double max_sigmas) {
  ProjectionDiffOptions options;
  options.range_mm = range_mm;
  options.cols = grid.first;
  options.rows = grid.second;
  options.max_sigmas = max_sigmas;
  const std::optional<IntrinsicsCovariance> ca = a.Covariance(), cb = b.Covariance();
  return DiffDict(Take(WithoutGil([&] {
    return DiffProjections(a.intrinsics(), ca ? &*ca : nullptr, b.intrinsics(), cb ? &*cb : nullptr, options);
  })));
}

// ---- options from keyword arguments -------------------------------------------------------

double PixelSigmaArg(const py::object& pixel_sigma) {
  if (pixel_sigma.is_none()) return 0.0;
  const double sigma = pixel_sigma.cast<double>();
  if (!(sigma > 0) || !std::isfinite(sigma)) {
    throw py::value_error("pixel_sigma: expected a positive number of px, or None (estimated), got " +
                          FormatNumber(sigma));
  }
  return sigma;
}

ImagePoseOptions PoseOptions(const Camera& camera, const std::string& estimator, const py::object& pixel_sigma,
                             bool intrinsics_covariance, const std::string& detector, int threads) {
  ImagePoseOptions options;
  options.estimator = Take(ParseEstimator(estimator));
  options.pixel_sigma_px = PixelSigmaArg(pixel_sigma);
  if (intrinsics_covariance) options.intrinsics_covariance = camera.Covariance();
  options.detect.chessboard = Take(ParseChessboardDetector(detector));
  options.threads = threads;
  Check(options.Validate());
  return options;
}

std::vector<std::string> PathsArg(const py::object& paths) {
  if (py::isinstance<py::str>(paths)) return {paths.cast<std::string>()};
  std::vector<std::string> list;
  for (const py::handle& p : paths) list.push_back(py::str(p).cast<std::string>());
  return list;
}

void ApplyEstimators(const py::object& estimators, SystemDesign* design) {
  if (estimators.is_none()) return;
  std::string names;
  if (py::isinstance<py::str>(estimators)) {
    names = estimators.cast<std::string>();
  } else {
    for (const py::handle& e : estimators) names += (names.empty() ? "" : ",") + py::str(e).cast<std::string>();
  }
  design->estimators = Take(ParseEstimatorList(names));
}

// visibility: None keeps the design's, else a spec (visibility.h: "all", "in_image:5", "points:0-11").
void ApplyVisibility(const py::object& visibility, SystemDesign* design) {
  if (visibility.is_none()) return;
  StatusOr<Visibility> parsed = Visibility::Parse(visibility.cast<std::string>());
  Check(parsed.status().WithContext("visibility"));
  design->visibility = *parsed;
  Check(design->visibility.Validate(design->target).WithContext("visibility"));
}

// ---- the functions ---------------------------------------------------------------------------

PoseResult EstimatePoseBinding(const Camera& camera, const Target& target, const py::object& pixels,
                               const std::string& estimator, const py::object& pixel_sigma, bool circles,
                               bool intrinsics_covariance) {
  Detection detection;
  detection.status = DetectionStatus::kOk;
  const std::vector<Eigen::Vector2d> all = PixelsArg(pixels, "pixels");
  Check(CheckImagePointCount(target.target, all.size()).WithContext("pixels"));
  // A NaN row is a point not seen (a partial view of a coded target, as detect returns it).
  for (size_t i = 0; i < all.size(); ++i) {
    if (!all[i].allFinite()) continue;
    detection.ids.push_back(static_cast<int>(i));
    detection.pixels.push_back(all[i]);
  }
  detection.circles = circles;
  const ImagePoseOptions options = PoseOptions(camera, estimator, pixel_sigma, intrinsics_covariance, "auto", 1);
  PoseResult result{WithoutGil([&] {
    return PoseFromDetection(camera.intrinsics(), target.target, std::move(detection), options, "pixels");
  })};
  result.RequireOk();
  return result;
}

py::object DetectBinding(const py::array& image, const Target& target, const std::string& detector, bool return_ids) {
  if (image.dtype().kind() != 'u' || image.itemsize() != 1) {
    throw py::value_error("image: expected an 8-bit image (uint8), got dtype " + py::str(image.dtype()).cast<std::string>());
  }
  const bool colour = image.ndim() == 3 && (image.shape(2) == 3 || image.shape(2) == 4);
  if (!(image.ndim() == 2 || colour || (image.ndim() == 3 && image.shape(2) == 1))) {
    throw py::value_error("image: expected a height x width gray or height x width x 3 BGR array, got shape " +
                          ShapeText(image));
  }
  using Array = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;
  const Array pixels = Array::ensure(image);  // contiguous (a copy only for a strided view)
  const int channels = colour ? static_cast<int>(image.shape(2)) : 1;
  const cv::Mat mat(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)), CV_8UC(channels),
                    const_cast<uint8_t*>(pixels.data()));
  DetectOptions options;
  options.chessboard = Take(ParseChessboardDetector(detector));
  const Detection detection = WithoutGil([&] { return DetectTarget(mat, target.target, options); });
  if (detection.status != DetectionStatus::kOk) {
    throw DetectionFailure(DetectionStatusName(detection.status), detection.message);
  }
  if (!return_ids) return PointsArray(PixelsByTargetPoint(detection, target.target.size()));
  py::array_t<int> ids(static_cast<py::ssize_t>(detection.ids.size()));
  std::copy(detection.ids.begin(), detection.ids.end(), ids.mutable_data());
  return py::make_tuple(ids, PointsArray(detection.pixels));
}

py::object PoseImagesBinding(const Camera& camera, const Target& target, const py::object& paths, int threads,
                             const std::string& estimator, const py::object& pixel_sigma, const std::string& detector,
                             bool intrinsics_covariance, bool as_rows) {
  const ImagePoseOptions options =
      PoseOptions(camera, estimator, pixel_sigma, intrinsics_covariance, detector, threads);
  const std::vector<std::string> files = Take(ExpandImagePaths(PathsArg(paths)));
  std::vector<ImagePose> poses =
      WithoutGil([&] { return EstimateImagePoses(files, camera.intrinsics(), target.target, options); });
  if (as_rows) return RowsFromCsv(ImagePosesCsv(poses));
  py::list results;
  for (ImagePose& p : poses) results.append(PoseResult{std::move(p)});
  return results;
}

py::list BudgetBinding(const Design& design, const py::object& estimators, const py::object& camera,
                       const py::object& visibility) {
  SystemDesign d = design.design;
  ApplyEstimators(estimators, &d);
  ApplyVisibility(visibility, &d);
  if (!camera.is_none()) {
    const Camera& c = camera.cast<const Camera&>();
    if (!c.Covariance()) throw StatusError("camera: has no intrinsics covariance (a camera from p4pcal calibrate)");
    Check(ApplyCalibratedCamera(c.intrinsics(), *c.Covariance(), &d).WithContext("camera"));
  }
  const StatusOr<std::vector<Budget>> budgets = WithoutGil([&] { return ComputeDesignBudgets(d); });
  Check(budgets.status());
  return RowsFromCsv(BudgetCsv(*budgets));
}

py::list SimulateBinding(const Design& design, int trials, uint64_t seed, int threads, const std::string& noise_model,
                         const py::object& estimators, const py::object& visibility) {
  SystemDesign d = design.design;
  ApplyEstimators(estimators, &d);
  ApplyVisibility(visibility, &d);
  SimulateOptions options;
  options.trials = trials;
  options.seed = seed;
  options.threads = threads;
  options.noise_model = Take(ParseNoiseModel(noise_model));
  Check(options.Validate());
  const StatusOr<std::vector<SimulationRow>> rows = WithoutGil([&] { return Simulate(d, options); });
  Check(rows.status());
  return RowsFromCsv(SimulationCsv(*rows, options.noise_model));
}

CalibrationResult CalibrateBinding(const Target& target, const py::object& images, const py::object& corners,
                                   const py::object& views, const py::object& image_size, const std::string& model,
                                   bool fix_aspect_ratio, bool fix_principal_point, bool zero_tangent,
                                   const std::vector<std::string>& fix, bool board_warp, double outlier_sigma,
                                   const py::object& pixel_sigma, int threads, const std::string& detector,
                                   double working_range_mm, double max_uncertainty_px, bool keep_duplicates) {
  const int sources = !images.is_none() + !corners.is_none() + !views.is_none();
  if (sources != 1) throw py::value_error("calibrate: give exactly one of images, corners or views");
  CalibrateOptions options;
  options.model = Take(ParseCameraModel(model));
  options.fix_aspect_ratio = fix_aspect_ratio;
  options.fix_principal_point = fix_principal_point;
  options.zero_tangent = zero_tangent;
  options.fixed = fix;
  options.board_warp = board_warp;
  options.outlier_sigma = outlier_sigma;
  options.pixel_sigma_px = PixelSigmaArg(pixel_sigma);
  options.threads = threads;
  options.uncertainty_range_mm = working_range_mm;
  options.keep_duplicate_views = keep_duplicates;
  Check(options.Validate());
  VerdictOptions verdict_options;
  verdict_options.max_uncertainty_px = max_uncertainty_px;
  Check(verdict_options.Validate());
  CalibrationInput input;
  if (!images.is_none()) {
    if (!image_size.is_none()) throw py::value_error("image_size: goes with corners or views (images carry their size)");
    DetectOptions detect;
    detect.chessboard = Take(ParseChessboardDetector(detector));
    const std::vector<std::string> files = Take(ExpandImagePaths(PathsArg(images)));
    input = Take(WithoutGil([&] { return CalibrationViewsFromImages(files, target.target, detect, threads); }));
  } else {
    if (image_size.is_none()) throw py::value_error("image_size: (width, height) in px is needed with corners or views");
    const auto [width, height] = image_size.cast<std::pair<int, int>>();
    input.width_px = width;
    input.height_px = height;
    if (!corners.is_none()) {
      input.views = Take(CalibrationViewsFromCornersFile(py::str(corners).cast<std::string>(), target.target));
    } else {
      int index = 0;
      for (const py::handle& v : views) {
        CalibrationView view;
        view.name = "view " + std::to_string(index++);
        if (v.is_none()) {
          view.status = "not_found";
          view.message = "no detection given";
        } else {
          view.pixels_px = PixelsArg(v, ("views[" + std::to_string(index - 1) + "]").c_str());
          Check(CheckImagePointCount(target.target, view.pixels_px.size()).WithContext(view.name));
        }
        input.views.push_back(std::move(view));
      }
    }
  }
  Calibration calibration =
      Take(WithoutGil([&] { return Calibrate(target.target, input.width_px, input.height_px, input.views, options); }));
  Verdict verdict = Take(JudgeCalibration(calibration, verdict_options));
  return CalibrationResult{std::move(calibration), target.target, std::move(verdict), std::move(input.views), options};
}

// One ranked candidate as a dict: `p4pcal next-view --output`'s fields.
py::dict CandidateDict(int rank, const std::string& image, const ViewOutlook& o, const NextViewPlanner& planner) {
  py::dict d;
  d["rank"] = rank;
  d["image"] = image;
  d["expected_objective"] = o.objective;
  d["met"] = o.met;
  d["n_points"] = o.n_points;
  double distance = 0, tilt = 0;
  TargetGeometry(planner.target(), o.camera_from_target, &distance, &tilt);
  d["distance_mm"] = distance;
  d["tilt_deg"] = tilt;
  const Attitude a = o.camera_from_target.attitude();
  d["attitude_deg"] = ToVector(Eigen::Vector3d(DegFromRad(a.azimuth_rad), DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad)));
  d["translation_mm"] = ToVector(o.camera_from_target.translation_mm);
  d["outline_px"] = PointsArray(TargetOutlinePx(planner.camera(), planner.target(), o.camera_from_target));
  return d;
}

py::dict NextViewBinding(const CalibrationResult& r, const Target& target, const std::string& objective,
                         const py::object& candidates, int count, int samples, double min_distance_mm,
                         double max_distance_mm, double max_tilt_deg, int seed, double max_uncertainty_px) {
  if (target.target.points_mm != r.target.points_mm) throw py::value_error("target: not the calibration's target");
  NextViewOptions next;
  Check(ParseNextViewObjective(objective, r.calibration.model, &next));
  next.required_px = max_uncertainty_px;
  next.range_mm = r.calibration.projection_uncertainty.empty() ? 0.0 : r.calibration.projection_uncertainty[0].range_mm;
  const NextViewPlanner planner = Take(NextViewPlanner::Create(r.target, r.views, r.options, r.calibration, next));
  std::vector<std::pair<std::string, ViewOutlook>> ranked;
  if (!candidates.is_none()) {
    int index = 0;
    for (const py::handle& v : candidates) {
      CalibrationView view;
      view.name = "candidate " + std::to_string(index);
      view.pixels_px = PixelsArg(v, ("candidates[" + std::to_string(index++) + "]").c_str());
      ranked.emplace_back(view.name, Take(planner.WithView(view)));
    }
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.second.objective < b.second.objective; });
    if (count > 0 && static_cast<int>(ranked.size()) > count) ranked.resize(count);
  } else {
    FeasiblePoses feasible;
    feasible.samples = samples;
    feasible.min_distance_mm = min_distance_mm;
    feasible.max_distance_mm = max_distance_mm;
    feasible.max_tilt_deg = max_tilt_deg;
    feasible.seed = static_cast<unsigned>(seed);
    const ViewSuggestions suggested = Take(WithoutGil([&] { return SuggestViews(planner, feasible, count > 0 ? count : 5); }));
    for (const SuggestedView& v : suggested.views) ranked.emplace_back("sampled", v.outlook);
  }
  py::dict d;
  d["objective"] = NextViewObjectiveName(next.objective);
  d["unit"] = NextViewObjectiveUnit(next.objective);
  d["current_objective"] = planner.current().objective;
  d["met"] = planner.current().met;
  py::list list;
  for (size_t i = 0; i < ranked.size(); ++i) list.append(CandidateDict(static_cast<int>(i) + 1, ranked[i].first, ranked[i].second, planner));
  d["candidates"] = list;
  return d;
}

const char* kEstimatePoseDoc = R"(The pose camera_from_target (x_camera = R x_target + t) of a planar target from its observed,
distorted pixels, with its covariance: `p4pcal pose` on pixels instead of an image.

  camera      p4pcal.Camera (p4pcal.load_camera or p4pcal.Camera.from_opencv)
  target      p4pcal.Target (p4pcal.target("checkerboard:9x6:25"))
  pixels      n x 2 float64, px: one per target point, in target order (pixel centres at
              integer coordinates, origin top-left, as OpenCV)
  estimator   "refined" (Ceres refinement from the closed form), "closed_form" or "paper"
              (the seed's eq. 7-11 as printed)
  pixel_sigma image noise, px; None: estimated from the residuals when 2n - 6 >= 10, else
              0.3 px assumed (the Pose's message says which)
  circles     True when the pixels are measured circle centres (p4pcal.detect on a circle grid):
              their perspective bias is removed, iterating with the pose
  intrinsics_covariance  add the camera's intrinsics covariance (a camera from p4pcal
              calibrate) to the pose covariance

Returns a Pose: attitude_deg (azimuth, pitch, roll), translation_mm, rvec (OpenCV Rodrigues),
covariance (6 x 6, azimuth, pitch, roll [deg], tx, ty, tz [mm]), sigma (its 1-sigma), rms_px,
ambiguous (the mirror pose is not excluded). Raises p4pcal.Error when no pose can be estimated,
ValueError for an argument of the wrong shape.)";

}  // namespace
}  // namespace p4pcal::python

PYBIND11_MODULE(p4pcal, m) {
  using namespace p4pcal;
  using namespace p4pcal::python;
  m.doc() =
      "p4pcal: camera attitude and intrinsic calibration from planar targets, with the uncertainty of every "
      "result.\n\nAngles in degrees and lengths in mm at this interface; pose quantities and covariances in the "
      "order (azimuth, pitch, roll, tx, ty, tz) of docs/conventions.md.";
  m.attr("__version__") = Version();
  // The tool's caps: OpenCV's decoded-image ceiling as the CLI sets it (detect.h); it takes effect
  // unless OpenCV decoded an image in this process before (cv2.imread before import p4pcal).
  LimitOpenCvImageSize();

  static py::exception<StatusError> error(m, "Error", PyExc_RuntimeError);
  error.doc() = "A p4pcal call failed on its input; the message names the file, key, point or image.";
  static py::exception<DetectionFailure> detection_error(m, "DetectionError", error.ptr());
  detection_error.doc() = "The target was not detected: `status` (not_found, unreadable, ...) and `reason`.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const DetectionFailure& e) {
      const py::object cls = py::reinterpret_borrow<py::object>(detection_error);
      py::object instance = cls(e.what());
      instance.attr("status") = e.status;
      instance.attr("reason") = e.reason;
      PyErr_SetObject(detection_error.ptr(), instance.ptr());
    } catch (const StatusError& e) {
      error(e.what());
    }
  });

  py::class_<Camera>(m, "Camera", "A camera's intrinsics, px: OpenCV's pinhole model with distortion, or a fisheye lens (lens).")
      .def_static("from_opencv", &CameraFromOpenCv, py::arg("K"), py::arg("dist"), py::arg("image_size"),
                  "Camera.from_opencv(K, dist, image_size): K the 3 x 3 camera matrix [fx 0 cx; 0 fy cy; 0 0 1] "
                  "(px), dist OpenCV's 4, 5, 8 (or 12, 14 with zero tail) distortion coefficients, image_size "
                  "(width, height) px.")
      .def_static("from_opencv_fisheye", &CameraFromOpenCvFisheye, py::arg("K"), py::arg("D"), py::arg("image_size"),
                  "Camera.from_opencv_fisheye(K, D, image_size): a Kannala-Brandt lens as cv::fisheye has it: K the "
                  "3 x 3 camera matrix (px), D its 4 coefficients k1 k2 k3 k4, image_size (width, height) px.")
      .def_property_readonly("lens", [](const Camera& c) { return LensModelName(c.intrinsics().lens); },
                             "the lens model: brown_conrady, kannala_brandt (cv::fisheye's) or double_sphere")
      .def_property_readonly("K", [](const Camera& c) {
        const Intrinsics& i = c.intrinsics();
        Eigen::Matrix3d k;
        k << i.fx_px, 0, i.cx_px, 0, i.fy_px, i.cy_px, 0, 0, 1;
        return ToArray(k);
      }, "3 x 3 camera matrix, px")
      .def_property_readonly("dist", [](const Camera& c) {
        const std::vector<double> d = OpenCvDistortionCoefficients(c.intrinsics());
        return ToVector(Eigen::Map<const Eigen::VectorXd>(d.data(), d.size()));
      }, "the lens's coefficients: OpenCV's k1 k2 p1 p2 k3 (and k4 k5 k6 when not all zero); cv::fisheye's "
         "k1 k2 k3 k4 (kannala_brandt); xi alpha (double_sphere)")
      .def_property_readonly("image_size", [](const Camera& c) {
        return std::make_pair(c.intrinsics().width_px, c.intrinsics().height_px);
      }, "(width, height), px")
      .def_property_readonly("intrinsics_names", [](const Camera& c) {
        return c.file.calibration ? c.file.calibration->intrinsics_names : std::vector<std::string>{};
      }, "names of the calibrated parameters, in the covariance's order (empty without a calibration)")
      .def_property_readonly("intrinsics_covariance", [](const Camera& c) -> py::object {
        if (!c.file.calibration) return py::none();
        return ToArray(c.file.calibration->intrinsics_covariance);
      }, "covariance of the calibrated intrinsics in intrinsics_names order (px, unitless), or None")
      .def("save", [](const Camera& c, const std::string& path) {
        const CameraCalibrationInfo* info = c.file.calibration ? &*c.file.calibration : nullptr;
        Check(SaveCameraFile(path, c.intrinsics(), info));
      }, py::arg("path"), "Writes an OpenCV FileStorage YAML camera file (with the calibration record), atomically.")
      .def("__repr__", [](const Camera& c) {
        const Intrinsics& i = c.intrinsics();
        return "<p4pcal.Camera " + std::to_string(i.width_px) + "x" + std::to_string(i.height_px) + " fx=" +
               FormatNumber(i.fx_px, 8) + " fy=" + FormatNumber(i.fy_px, 8) + " cx=" + FormatNumber(i.cx_px, 8) +
               " cy=" + FormatNumber(i.cy_px, 8) + (c.file.calibration ? " calibrated" : "") + ">";
      });
  m.def("load_camera", [](const std::string& path) { return Camera{Take(LoadCameraFileWithCalibration(path))}; },
        py::arg("path"),
        "load_camera(path) -> Camera: an OpenCV FileStorage YAML (with p4pcal calibrate's covariance when present), "
        "a ROS camera_info YAML, a Kalibr camchain (cam0) or p4pcal's own camera YAML, as `p4pcal pose --camera` reads.");

  py::class_<Target>(m, "Target", "A planar target: numbered points in its Z = 0 plane, mm.")
      .def_property_readonly("points_mm", [](const Target& t) {
        Eigen::MatrixXd p = Eigen::MatrixXd::Zero(t.target.size(), 3);
        for (int i = 0; i < t.target.size(); ++i) p.row(i).head<2>() = t.target.points_mm[i].transpose();
        return ToArray(p);
      }, "n x 3 target points (X, Y, 0), mm, in target order")
      .def_property_readonly("type", [](const Target& t) { return TargetTypeName(t.target.type); })
      .def_property_readonly("spacing_mm", [](const Target& t) { return t.target.spacing_mm; },
                             "grid spacing (the square's side), mm")
      .def("__len__", [](const Target& t) { return t.target.size(); })
      .def("__repr__", [](const Target& t) { return "<p4pcal.Target " + t.target.Describe() + ">"; });
  m.def("target", [](const std::string& spec) { return Target{Take(ParseTargetSpec(spec))}; }, py::arg("spec"),
        "target(spec) -> Target: checkerboard:COLSxROWS:PITCH_MM (inner corners), circles:COLSxROWS:PITCH_MM, "
        "acircles:COLSxROWS:PITCH_MM, square:SIDE_MM[:MARKER_DIAMETER_MM], charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT"
        "[:legacy], aprilgrid:COLSxROWS:TAG_MM:SPACING_RATIO, a YAML target file (lengths in mm; docs/config.md) "
        "or a Kalibr target YAML.");

  py::class_<PoseResult>(m, "Pose", "A pose camera_from_target with its uncertainty (angles deg, lengths mm).")
      .def_property_readonly("ok", &PoseResult::ok)
      .def_property_readonly("image", [](const PoseResult& r) { return r.pose.image; })
      .def_property_readonly("status", [](const PoseResult& r) { return r.pose.StatusName(); },
                             "ok, the detection's status (not_found, unreadable, ...) or estimation_failed")
      .def_property_readonly("message", [](const PoseResult& r) { return r.pose.message; })
      .def_property_readonly("estimator", [](const PoseResult& r) { return EstimatorName(r.pose.estimate.estimator); })
      .def_property_readonly("attitude_deg", [](const PoseResult& r) { r.RequireOk(); return ToVector(r.Attitude()); },
                             "(azimuth, pitch, roll), deg: R = R_Y(roll) R_X(pitch) R_Z(azimuth), seed eq. 4")
      .def_property_readonly("translation_mm", [](const PoseResult& r) {
        r.RequireOk();
        return ToVector(r.pose.estimate.camera_from_target.translation_mm);
      }, "t of x_camera = R x_target + t, mm")
      .def_property_readonly("rotation", [](const PoseResult& r) { r.RequireOk(); return ToArray(r.Rotation()); },
                             "R (3 x 3)")
      .def_property_readonly("rvec", [](const PoseResult& r) { r.RequireOk(); return ToVector(RvecFromRotation(r.Rotation())); },
                             "OpenCV's Rodrigues vector of R, rad (cv2.solvePnP's rvec)")
      .def_property_readonly("covariance", [](const PoseResult& r) {
        return CovarianceOrNone(r, r.pose.covariance.quantities, r.pose.has_covariance);
      }, "6 x 6 covariance of (azimuth, pitch, roll [deg], tx, ty, tz [mm]): image noise plus, when included, the "
         "intrinsics' share; None when it could not be computed (message says why)")
      .def_property_readonly("covariance_pixels", [](const PoseResult& r) {
        return CovarianceOrNone(r, r.pose.pixels_covariance, r.pose.has_covariance);
      }, "the image-noise share of covariance (deg, mm)")
      .def_property_readonly("covariance_intrinsics", [](const PoseResult& r) {
        return CovarianceOrNone(r, r.pose.intrinsics_covariance, r.pose.has_intrinsics_covariance);
      }, "the intrinsics' share of covariance (deg, mm), or None")
      .def_property_readonly("sigma", [](const PoseResult& r) -> py::object {
        if (!r.ok() || !r.pose.has_covariance) return py::none();
        return ToVector(DegreesCovariance(r.pose.covariance.quantities).diagonal().cwiseSqrt());
      }, "1-sigma of (azimuth, pitch, roll [deg], tx, ty, tz [mm])")
      .def_property_readonly("pixel_sigma_px", [](const PoseResult& r) { return r.pose.covariance.sigma_px; },
                             "the image noise the covariance is scaled by, px")
      .def_property_readonly("rms_px", [](const PoseResult& r) { return r.pose.rms_px; }, "RMS reprojection error, px")
      .def_property_readonly("ambiguous", [](const PoseResult& r) { return r.pose.refined.ambiguous; },
                             "the mirror pose (the other planar solution) is not excluded by the chi-square test")
      .def_property_readonly("near_gimbal_limit", [](const PoseResult& r) { return r.pose.near_gimbal_limit; })
      .def_property_readonly("points_px", [](const PoseResult& r) { return PointsArray(r.pose.points_px); },
                             "the pixels used, n x 2 (circle centres with their perspective bias removed)")
      .def_property_readonly("reprojected_px", [](const PoseResult& r) { return PointsArray(r.pose.reprojected); },
                             "the target points reprojected at the estimate, n x 2")
      .def("__repr__", [](const PoseResult& r) {
        if (!r.ok()) return "<p4pcal.Pose " + std::string(r.pose.StatusName()) + ": " + r.pose.message + ">";
        const Eigen::Vector3d a = r.Attitude();
        const Eigen::Vector3d& t = r.pose.estimate.camera_from_target.translation_mm;
        return "<p4pcal.Pose attitude_deg=(" + FormatNumber(a(0), 7) + ", " + FormatNumber(a(1), 7) + ", " +
               FormatNumber(a(2), 7) + ") translation_mm=(" + FormatNumber(t(0), 7) + ", " + FormatNumber(t(1), 7) +
               ", " + FormatNumber(t(2), 7) + ")>";
      });
  m.def("estimate_pose", &EstimatePoseBinding, py::arg("camera"), py::arg("target"), py::arg("pixels"),
        py::arg("estimator") = "refined", py::arg("pixel_sigma") = py::none(), py::arg("circles") = false,
        py::arg("intrinsics_covariance") = true, kEstimatePoseDoc);
  m.def("detect", &DetectBinding, py::arg("image"), py::arg("target"), py::arg("detector") = "auto",
        py::arg("return_ids") = false,
        "The target's pixels in an image: n x 2 float64, px, one row per target point in target order; a row "
        "of NaN is a point not seen (ChArUco and AprilGrid boards may be seen in part; estimate_pose and "
        "calibrate take such rows). return_ids=True: (ids, pixels) of the points found only, ids the 0-based "
        "target point ids (OpenCV's ChArUco corner ids, Kalibr's AprilGrid corner ids).\n\n"
        "image: a uint8 numpy image, height x width gray or height x width x 3 BGR (cv2.imread's). detector: "
        "checkerboards' auto (classic, then sector-based), sb or classic. Circle centres are as measured (pass "
        "circles=True to estimate_pose to remove their perspective bias). Raises p4pcal.DetectionError (status, "
        "reason) when the target is not found.");
  m.def("pose_images", &PoseImagesBinding, py::arg("camera"), py::arg("target"), py::arg("paths"),
        py::arg("threads") = 1, py::arg("estimator") = "refined", py::arg("pixel_sigma") = py::none(),
        py::arg("detector") = "auto", py::arg("intrinsics_covariance") = true, py::arg("as_rows") = true,
        "`p4pcal pose` on image files, directories (their images, sorted) or glob patterns, on `threads` threads. "
        "Returns one dict per image with the columns of `p4pcal pose --csv` (angles deg, lengths mm, px; a failed "
        "image has its status and message, the others go on), which pandas.DataFrame takes; as_rows=False: "
        "a list of Pose instead.");

  py::class_<Design>(m, "Design", "A rig design: camera, target, nominal poses, error sources (docs/config.md).")
      .def_property_readonly("camera", [](const Design& d) { return Camera{{d.design.camera, std::nullopt}}; })
      .def_property_readonly("target", [](const Design& d) { return Target{d.design.target}; })
      .def_property_readonly("attitudes_deg", [](const Design& d) {
        Eigen::MatrixXd a(d.design.attitudes.size(), 3);
        for (size_t i = 0; i < d.design.attitudes.size(); ++i) a.row(i) = d.design.attitudes[i].Vector().transpose() * DegFromRad(1.0);
        return ToArray(a);
      }, "nominal attitudes, one (azimuth, pitch, roll) per row, deg")
      .def_property_readonly("translation_mm", [](const Design& d) { return ToVector(d.design.translation_mm); })
      .def_property_readonly("visibility", [](const Design& d) { return d.design.visibility.Spec(); },
                             "the target points each nominal pose sees (docs/config.md visibility)")
      .def_property_readonly("estimators", [](const Design& d) {
        std::vector<std::string> names;
        for (Estimator e : d.design.estimators) names.push_back(EstimatorName(e));
        return names;
      });
  m.def("load_design", [](const std::string& path) { return Design{Take(LoadSystemDesign(path))}; }, py::arg("path"),
        "load_design(path) -> Design: a system-design YAML (docs/config.md), as `p4pcal budget --config` reads.");
  m.def("seed_design", [] { return Design{SeedDesign()}; },
        "seed_design() -> Design: the seed's Tables 1-2 (Zhu et al. 2018), data/zhu2018_table1.yaml.");
  m.def("budget", &BudgetBinding, py::arg("design"), py::arg("estimators") = py::none(), py::arg("camera") = py::none(),
        py::arg("visibility") = py::none(),
        "The first-order error budget (seed eq. 12-22) per estimator, attitude, quantity and source: the rows of "
        "`p4pcal budget --csv` as dicts (angles deg, lengths mm). estimators: names overriding the design's "
        "(\"paper\", \"closed_form\", \"refined\"); camera: a calibrated camera whose standard deviations of cx, cy "
        "(px) and fx, fy (%) replace the design's principal-point and focal-length errors; visibility: the points "
        "each pose sees, overriding the design's (\"all\", \"in_image\", \"in_image:MARGIN_PX\", \"points:0-11,24\"; "
        "n_points says how many).");
  m.def("simulate", &SimulateBinding, py::arg("design"), py::arg("trials") = 10000, py::arg("seed") = 1,
        py::arg("threads") = 1, py::arg("noise_model") = "gaussian", py::arg("estimators") = py::none(),
        py::arg("visibility") = py::none(),
        "Monte Carlo of the design beside the budget's prediction: the rows of `p4pcal simulate --csv` as dicts "
        "(angles deg, lengths mm). The same seed gives the same numbers at any thread count; noise_model gaussian, "
        "uniform or random_sign; visibility as for budget.");

  py::class_<CalibrationResult>(m, "Calibration", "Intrinsics with their covariance, and every view's pose.")
      .def_property_readonly("camera", [](const CalibrationResult& r) {
        return Camera{{r.calibration.camera, r.calibration.Info()}};
      }, "the calibrated Camera, with its covariance (save() writes the OpenCV camera file)")
      .def_property_readonly("model", [](const CalibrationResult& r) { return CameraModelName(r.calibration.model); })
      .def_property_readonly("rms_px", [](const CalibrationResult& r) { return r.calibration.rms_px; },
                             "RMS reprojection error per point, px (OpenCV's)")
      .def_property_readonly("pixel_sigma_px", [](const CalibrationResult& r) { return r.calibration.sigma_px; })
      .def_property_readonly("n_points", [](const CalibrationResult& r) { return r.calibration.n_points; })
      .def_property_readonly("degrees_of_freedom", [](const CalibrationResult& r) { return r.calibration.degrees_of_freedom; })
      .def_property_readonly("note", [](const CalibrationResult& r) { return r.calibration.note; },
                             "what the calibration held that was asked free, or an ambiguity it found, and why; "
                             "empty when none (a double sphere's xi at its singular point 0, or a second fit within "
                             "the noise)")
      .def_property_readonly("intrinsics_names", [](const CalibrationResult& r) { return r.calibration.Info().intrinsics_names; })
      .def_property_readonly("intrinsics", [](const CalibrationResult& r) {
        const IntrinsicParameters p = r.calibration.camera.Parameters();
        py::dict d;
        for (int k : r.calibration.parameters) d[IntrinsicParameterName(k, r.calibration.camera.lens)] = p[k];
        return d;
      }, "the model's parameters by name (px, unitless)")
      .def_property_readonly("intrinsics_std_dev", [](const CalibrationResult& r) {
        const CameraCalibrationInfo info = r.calibration.Info();
        const Eigen::VectorXd sd = info.StdDev();
        py::dict d;
        for (size_t i = 0; i < info.intrinsics_names.size(); ++i) d[py::str(info.intrinsics_names[i])] = sd(i);
        return d;
      }, "1-sigma of each parameter by name (0 for a held one)")
      .def_property_readonly("intrinsics_covariance", [](const CalibrationResult& r) {
        return ToArray(r.calibration.Info().intrinsics_covariance);
      }, "covariance in intrinsics_names order, the views' poses marginalised")
      .def_property_readonly("board_warp_mm", [](const CalibrationResult& r) { return ToVector(r.calibration.board_warp_mm); })
      .def_property_readonly("verdict", [](const CalibrationResult& r) { return FindingsList(r.verdict); },
                             "is it good enough: one dict per check (check, severity ok|warning|failure, figure, "
                             "threshold, unit, option, summary, action), as `p4pcal calibrate` prints them")
      .def_property_readonly("verdict_headline", [](const CalibrationResult& r) { return r.verdict.headline; },
                             "the verdict in one line, the overall judgement first")
      .def_property_readonly("verdict_severity", [](const CalibrationResult& r) { return SeverityName(r.verdict.severity()); },
                             "the worst finding's severity: ok, warning or failure")
      .def_property_readonly("views", [](const CalibrationResult& r) { return RowsFromCsv(CalibrationViewsCsv(r.calibration)); },
                             "one dict per view with the columns of `p4pcal calibrate --csv`")
      .def_property_readonly("projection_uncertainty", [](const CalibrationResult& r) {
        py::list grids;
        for (const ProjectionUncertainty& u : r.calibration.projection_uncertainty) {
          Eigen::MatrixXd sigma(u.rows, u.cols);
          for (int i = 0; i < u.rows; ++i) {
            for (int j = 0; j < u.cols; ++j) sigma(i, j) = u.sigma_px[i * u.cols + j];
          }
          py::dict g;
          g["range_mm"] = u.range_mm;
          g["sigma_px"] = ToArray(sigma);
          g["pixels_px"] = PointsArray(u.pixels_px);
          grids.append(g);
        }
        return grids;
      }, "per range (the median board range, then infinity): sigma_px (rows x cols grid over the image, px) "
         "and the cells' pixels_px");
  m.def("calibrate", &CalibrateBinding, py::arg("target"), py::arg("images") = py::none(), py::kw_only(),
        py::arg("corners") = py::none(), py::arg("views") = py::none(), py::arg("image_size") = py::none(),
        py::arg("model") = "opencv5", py::arg("fix_aspect_ratio") = false, py::arg("fix_principal_point") = false,
        py::arg("zero_tangent") = false, py::arg("fix") = std::vector<std::string>{}, py::arg("board_warp") = false,
        py::arg("outlier_sigma") = 0.0, py::arg("pixel_sigma") = py::none(), py::arg("threads") = 1,
        py::arg("detector") = "auto", py::arg("working_range_mm") = 0.0, py::arg("max_uncertainty_px") = 0.0,
        py::arg("keep_duplicates") = false,
        "`p4pcal calibrate`: intrinsics and their covariance from images (paths, directories or globs), a corners "
        "file in mrcal's format (with image_size=(width, height) px), or views (a list of n x 2 pixel arrays, None "
        "for a view without detection, with image_size). model: pinhole, opencv4, opencv5, opencv8, kb4 or ds; "
        "fix: parameter names held at their start; outlier_sigma K > 0 drops points beyond K sigma; pixel_sigma px "
        "or None (estimated); working_range_mm: the range of the projection-uncertainty map the verdict judges "
        "(0: the median board range); max_uncertainty_px > 0: the verdict fails above it; keep_duplicates: use "
        "every copy of a view (default: once). The result's verdict says whether it is good enough.");
  m.def("next_view", &NextViewBinding, py::arg("calibration"), py::arg("target"), py::kw_only(),
        py::arg("objective") = "worst", py::arg("candidates") = py::none(), py::arg("count") = 0,
        py::arg("samples") = 1000, py::arg("min_distance_mm") = 0.0, py::arg("max_distance_mm") = 0.0,
        py::arg("max_tilt_deg") = 50.0, py::arg("seed") = 1, py::arg("max_uncertainty_px") = 0.0,
        "`p4pcal next-view`: which view to take next after `calibration` (p4pcal.calibrate's result) of `target`. "
        "objective: worst or mean (projection uncertainty at the calibration's working range, px), or parameter "
        "names with optional required sigmas ('fx,cx', 'fx=0.5,k1=0.002': the largest sigma over its requirement "
        "or its current value). candidates: a list of n x 2 pixel arrays (frames not yet used) to rank, or None: "
        "`samples` feasible poses (target centre min_distance_mm..max_distance_mm away, 0: from the views; tilt up "
        "to max_tilt_deg) refined by local search. count: how many to return (0: 5 sampled, or every candidate). "
        "Returns a dict: objective, unit, current_objective, met (with max_uncertainty_px > 0, or required "
        "sigmas), and candidates best first (rank, image, expected_objective, met, n_points, distance_mm, tilt_deg, "
        "attitude_deg, translation_mm, outline_px: where the target should appear, px).");
  m.def("diff", &DiffBinding, py::arg("a"), py::arg("b"), py::kw_only(), py::arg("range_mm") = 0.0,
        py::arg("grid") = std::pair<int, int>{32, 24}, py::arg("max_sigmas") = 3.0,
        "`p4pcal diff`: are two calibrations (p4pcal.Camera) of one camera the same? Their projection difference "
        "over a grid of cells (cols, rows) with the best-fitting rotation (at infinity; and rotation and translation "
        "at range_mm > 0) taken out, in px and, when both carry a covariance, in units of its uncertainty. Returns "
        "a dict: consistent, with_uncertainty, summary, and maps (per range: dx_px, dy_px, sigma_px, sigmas as rows x "
        "cols arrays, pixels_px, median_px, max_px, sigmas_p95).");
}
