// SPDX-License-Identifier: Apache-2.0
// p4pcal.Calibration (with its views, residuals and verdict), Finding, CalibrationView, calibrate.
#include <filesystem>
#include <system_error>

#include "binding.h"
#include "options.h"
#include "p4pcal/analysis/judged_calibration.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/calibration_report.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/vision/detect.h"
#include "tables.h"

namespace p4pcal::python {
namespace {

struct CalibrationViewKind {};

// Per view, n x 2 (target order; NaN for a point not used), px.
py::list PerView(const Calibration& c, std::vector<Eigen::Vector2d> CalibratedView::*field) {
  py::list out;
  for (const CalibratedView& v : c.views) {
    out.append(PointsArray(v.*field));
  }
  return out;
}

py::dict FindingDict(const Finding& f) {
  py::dict d;
  d["check"] = f.name();
  d["severity"] = SeverityName(f.severity);
  d["figure"] = f.figure;
  d["threshold"] = f.threshold;
  d["unit"] = f.unit;
  d["option"] = f.option;
  d["summary"] = f.summary;
  d["action"] = f.action;
  return d;
}

void Write(const CalibrationResult& r, const py::object& path) {
  Check(CameraFileAllowed(r.verdict));
  const CameraCalibrationInfo info = r.calibration.Info();
  Check(WriteFilesAtomically({{StringArg(path, "path"), OpenCvCameraYaml(r.calibration.camera, &info, &r.verdict)}}));
}

void WriteReport(const CalibrationResult& r, const py::object& directory) {
  const std::filesystem::path dir(StringArg(directory, "directory"));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw StatusError(Status::FileError(dir.string() + ": cannot create the directory: " + ec.message()));
  std::vector<std::pair<std::string, std::string>> files;
  for (const ReportFile& file : CalibrationReport(r.calibration, r.target, &r.verdict)) {
    files.emplace_back((dir / file.name).string(), file.contents);
  }
  Check(WriteFilesAtomically(files));
}

// A (3, 1) array, as cv2 gives rvec and tvec.
py::array_t<double> ColumnVector(const Eigen::Vector3d& v) {
  py::array_t<double> a({3, 1});
  for (int i = 0; i < 3; ++i) a.mutable_at(i, 0) = v(i);
  return a;
}

// calibrate(target, [array, ...]): images are paths. A list of arrays is pixels (views=) or
// decoded images (detect each); the error says which argument takes it.
void RefuseArraysAsImages(const py::object& images) {
  if (py::isinstance<py::str>(images) || py::hasattr(images, "__fspath__") || !py::isinstance<py::iterable>(images)) return;
  int index = 0;
  for (const py::handle& item : images) {
    if (py::isinstance<py::array>(item)) {
      const py::array a = py::reinterpret_borrow<py::array>(item);
      const bool pixels = a.ndim() >= 2 && a.shape(a.ndim() - 1) == 2 && a.dtype().kind() == 'f';
      throw py::type_error("images[" + std::to_string(index) + "]: " +
                           (pixels ? std::string("a pixel array: pass the views' pixels as views=[...], with "
                                                 "image_size=(width, height) px")
                                   : std::string("an image array: images are paths; detect each with "
                                                 "p4pcal.detect(image, target) and pass views=[...], image_size=(w, h)")));
    }
    ++index;
  }
}

// The views from exactly one of images (files), corners (a corners file) or views (pixel arrays).
CalibrationInput Input(const Target& target, const py::object& images, const py::object& corners,
                       const py::object& views, const py::object& image_size, const py::object& detector,
                       const py::object& threads) {
  const int sources = !images.is_none() + !corners.is_none() + !views.is_none();
  if (sources != 1) InvalidArgument("calibrate: give exactly one of images, corners or views");
  if (!images.is_none()) {
    RefuseArraysAsImages(images);
    if (!image_size.is_none()) InvalidArgument("image_size: goes with corners or views (images carry their size)");
    DetectOptions detect;
    detect.detector = DetectorArg(detector);
    const std::vector<std::string> files = Take(ExpandImagePaths(PathsArg(images, "images")));
    const int workers = ThreadsArg(threads);  // (Python's objects are read here, with the GIL held)
    return Take(Interruptible::Run([&](const CancelFlag* cancel) {
      return CalibrationViewsFromImages(files, target.target, detect, {workers, nullptr, cancel});
    }));
  }
  if (image_size.is_none()) InvalidArgument("image_size: (width, height) in px is needed with corners or views");
  const Eigen::MatrixXd size = MatrixArg(image_size, "image_size", 1, 2);
  CalibrationInput input;
  input.width_px = static_cast<int>(size(0));
  input.height_px = static_cast<int>(size(1));
  if (!corners.is_none()) {
    input.views = Take(CalibrationViewsFromCornersFile(StringArg(corners, "corners"), target.target));
    return input;
  }
  for (const py::handle& v : views) {
    CalibrationView view;
    const std::string name = "views[" + std::to_string(input.views.size()) + "]";
    view.name = "view " + std::to_string(input.views.size());
    if (v.is_none()) {
      view.status = DetectionStatus::kNotFound;
      view.message = "no detection given";
    } else {
      view.pixels_px = PixelsArg(v, name);
      Check(CheckImagePointCount(target.target, view.pixels_px.size()).WithContext(name));
    }
    input.views.push_back(std::move(view));
  }
  return input;
}

}  // namespace

void ApplyCalibrationKeywords(const py::kwargs& overrides, const char* function, CalibrateOptions* options,
                              VerdictOptions* verdict_options) {
  // Each keyword to the table that has it: the calibration's options, or the verdict's.
  py::dict calibrate_keywords, verdict_keywords;
  for (const auto& [key, value] : overrides) {
    const bool verdict = FindField(VerdictOptionFields(), py::str(key), true) != nullptr;
    (verdict ? verdict_keywords : calibrate_keywords)[key] = value;
  }
  ApplyKeywords(CalibrateOptionFields(), calibrate_keywords, function, options, FieldNames(VerdictOptionFields()));
  ApplyKeywords(VerdictOptionFields(), verdict_keywords, function, verdict_options);
}

namespace {

CalibrationResult CalibrateBinding(const py::object& target_arg, const py::object& images, const py::object& corners,
                                   const py::object& views, const py::object& image_size, const py::object& options_arg,
                                   const py::object& verdict_arg, const py::object& threads, const py::object& detector,
                                   const py::kwargs& overrides) {
  const Target target = TargetArg(target_arg);
  CalibrateOptions options = OptionsArg<CalibrateOptions>(options_arg, "options", "CalibrateOptions");
  VerdictOptions verdict_options = OptionsArg<VerdictOptions>(verdict_arg, "verdict", "VerdictOptions");
  options.run.threads = ThreadsArg(threads);
  ApplyCalibrationKeywords(overrides, "calibrate", &options, &verdict_options);
  CalibrationInput input = Input(target, images, corners, views, image_size, detector, threads);
  return SolveCalibration(target, input.width_px, input.height_px, std::move(input.views), options, verdict_options);
}

std::string CalibrationRepr(const CalibrationResult& r) {
  const Calibration& c = r.calibration;
  int used = 0;
  for (const CalibratedView& v : c.views) used += v.used;
  return "<p4pcal.Calibration " + std::string(CameraModelName(c.model)) + " " + std::to_string(c.camera.width_px) +
         "x" + std::to_string(c.camera.height_px) + " fx=" + FormatNumber(c.camera.fx_px, 8) + " rms_px=" +
         FormatNumber(c.rms_px, 4) + " views=" + std::to_string(used) + "/" + std::to_string(c.views.size()) +
         " verdict=" + SeverityName(r.verdict.severity()) + ">";
}

using CalibrationClass = py::class_<CalibrationResult>;

void BindFindingAndView(py::module_& m) {
  py::class_<Finding>(m, "Finding", "One check of a calibration's verdict, as `p4pcal calibrate` prints it.")
      .def_property_readonly("check", &Finding::name, "the check's name (docs/verdict.md)")
      .def_property_readonly("severity", [](const Finding& f) { return SeverityName(f.severity); }, "ok, warning or failure")
      .def_readonly("figure", &Finding::figure, "the measured figure, in `unit` (NaN when none)")
      .def_readonly("threshold", &Finding::threshold, "the figure's limit, in `unit` (NaN when none)")
      .def_readonly("unit", &Finding::unit, "px, %, views, cells, p-value, ...")
      .def_readonly("option", &Finding::option, "the option that sets the threshold, and its default")
      .def_readonly("summary", &Finding::summary, "what was found, with the numbers")
      .def_readonly("action", &Finding::action, "what to do (empty when ok)")
      .def("to_dict", &FindingDict, "The finding as a dict keyed by its fields.")
      .def("__repr__", [](const Finding& f) {
        return "<p4pcal.Finding " + std::string(f.name()) + " " + SeverityName(f.severity) + ": " + f.summary + ">";
      });
  auto view_class = BindRowClass<CalibrationViewKind>(
      m, "CalibrationView", "One view of a calibration: a row of `p4pcal calibrate --csv`.", CalibrationViewColumns());
  // cv2.calibrateCamera's rvecs and tvecs, per view: camera_from_target as a (3, 1) Rodrigues
  // vector (rad) and translation (mm), from the row's attitude and translation (None: not used).
  view_class
      .def_property_readonly("rvec", [](const Row<CalibrationViewKind>& r) -> py::object {
        const Eigen::Vector3d deg(CellNumber(r.cells.at(5)), CellNumber(r.cells.at(6)), CellNumber(r.cells.at(7)));
        if (!deg.allFinite()) return py::none();
        const Attitude a = Attitude::FromDegrees(deg(0), deg(1), deg(2));
        return ColumnVector(RvecFromRotation(RotationFromAttitude(a)));
      }, "camera_from_target rotation as cv2's (3, 1) Rodrigues vector, rad (None: not used)")
      .def_property_readonly("tvec", [](const Row<CalibrationViewKind>& r) -> py::object {
        const Eigen::Vector3d t(CellNumber(r.cells.at(8)), CellNumber(r.cells.at(9)), CellNumber(r.cells.at(10)));
        if (!t.allFinite()) return py::none();
        return ColumnVector(t);
      }, "camera_from_target translation as cv2's (3, 1) tvec, mm (None: not used)");
}

// The solution: camera, model, fit, parameters and their uncertainty.
void AddSolution(CalibrationClass& cls) {
  cls.def_property_readonly("camera", [](const CalibrationResult& r) {
        return Camera{{r.calibration.camera, r.calibration.Info(), std::nullopt}};
      }, "the calibrated Camera, with its covariance (save() writes the OpenCV camera file)")
      .def_property_readonly("model", [](const CalibrationResult& r) { return CameraModelName(r.calibration.model); },
                             "the camera model: pinhole, opencv4, opencv5, opencv8, kb4, ds or splined")
      .def_property_readonly("rms_px", [](const CalibrationResult& r) { return r.calibration.rms_px; },
                             "RMS reprojection error per point, px (OpenCV's)")
      .def_property_readonly("pixel_sigma_px", [](const CalibrationResult& r) { return r.calibration.sigma_px; },
                             "the image noise the covariance is scaled by, px (estimated unless given)")
      .def_property_readonly("n_points", [](const CalibrationResult& r) { return r.calibration.n_points; },
                             "the observations used, points (each 2 residuals)")
      .def_property_readonly("degrees_of_freedom", [](const CalibrationResult& r) { return r.calibration.degrees_of_freedom; },
                             "2 n_points minus the free parameters (intrinsics, poses, warp)")
      .def_property_readonly("note", [](const CalibrationResult& r) { return r.calibration.note; },
                             "what the calibration held that was asked free, or an ambiguity it found, and why; "
                             "empty when none")
      .def_property_readonly("intrinsics_names", [](const CalibrationResult& r) { return r.calibration.Info().intrinsics_names; },
                             "the calibrated parameters' names, in the covariance's order")
      .def_property_readonly("intrinsics", [](const CalibrationResult& r) {
        const IntrinsicParameters p = r.calibration.camera.Parameters();
        py::dict d;
        for (int k : r.calibration.parameters) d[IntrinsicParameterName(k, r.calibration.camera.lens)] = p[k];
        return d;
      }, "the model's parameters by name (fx, fy, cx, cy px; distortion unitless)")
      .def_property_readonly("intrinsics_std_dev", [](const CalibrationResult& r) {
        const CameraCalibrationInfo info = r.calibration.Info();
        const Eigen::VectorXd sd = info.StdDev();
        py::dict d;
        for (size_t i = 0; i < info.intrinsics_names.size(); ++i) d[py::str(info.intrinsics_names[i])] = sd(i);
        return d;
      }, "1-sigma of each parameter by name, in its unit (0 for a held one)")
      .def_property_readonly("intrinsics_covariance", [](const CalibrationResult& r) {
        return r.calibration.Info().intrinsics_covariance;
      }, "covariance in intrinsics_names order, the views' poses marginalised")
      .def_property_readonly("board_warp_mm", [](const CalibrationResult& r) -> Eigen::Vector2d { return r.calibration.board_warp_mm; },
                             "(k_x, k_y): mrcal's board flatness model, mm (zero without board_warp)")
      .def_property_readonly("board_warp_covariance", [](const CalibrationResult& r) -> Eigen::Matrix2d {
        return r.calibration.board_warp_covariance;
      }, "the 2 x 2 covariance of board_warp_mm, mm^2");
}

// What the solution says and what a user keeps of it: verdict, views, residuals, files.
void AddOutputs(CalibrationClass& cls) {
  cls.def_property_readonly("verdict", [](const CalibrationResult& r) { return r.verdict.findings; },
                             "is it good enough: one Finding per check, as `p4pcal calibrate` prints them")
      .def_property_readonly("verdict_headline", [](const CalibrationResult& r) { return r.verdict.headline; },
                             "the verdict in one line, the overall judgement first")
      .def_property_readonly("verdict_severity", [](const CalibrationResult& r) { return SeverityName(r.verdict.severity()); },
                             "the worst finding's severity: ok, warning or failure")
      .def_property_readonly("views", [](const CalibrationResult& r) {
        return TableObject<CalibrationViewKind>(CalibrationViewCells(r.calibration), false);
      }, "one CalibrationView per view in input order (p4pcal.columns(views) for numpy columns)")
      .def_property_readonly("residuals_px", [](const CalibrationResult& r) {
        return PerView(r.calibration, &CalibratedView::residuals_px);
      }, "per view, n x 2 projection minus observation in target order, px (NaN for a point not used)")
      .def_property_readonly("points_px", [](const CalibrationResult& r) {
        return PerView(r.calibration, &CalibratedView::points_px);
      }, "per view, n x 2 observations in target order, px (NaN for a point not used)")
      .def_property_readonly("projection_uncertainty", [](const CalibrationResult& r) {
        py::list grids;
        for (const ProjectionUncertainty& u : r.calibration.projection_uncertainty) {
          using Grid = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
          py::dict g;
          g["range_mm"] = u.range_mm;
          g["sigma_px"] = Grid(Eigen::Map<const Grid>(u.sigma_px.data(), u.rows, u.cols));
          g["pixels_px"] = PointsArray(u.pixels_px);
          grids.append(g);
        }
        return grids;
      }, "per range (the median board range, then infinity; range_mm): sigma_px (rows x cols grid over the image, "
         "px) and the cells' pixels_px")
      .def("write", &Write, py::arg("path"),
           "Writes the OpenCV camera YAML `p4pcal calibrate --output` writes (with the covariance and the verdict), "
           "atomically; refused when the verdict says the parameters are not determined.")
      .def("write_report", &WriteReport, py::arg("directory"),
           "Writes `p4pcal calibrate --report`'s figures, report.md and report.html into `directory` (created if "
           "missing), each file atomically.")
      .def("to_dict", [](const CalibrationResult& r) {
        py::dict d;
        d["model"] = CameraModelName(r.calibration.model);
        d["image_size"] = std::make_pair(r.calibration.camera.width_px, r.calibration.camera.height_px);
        d["rms_px"] = r.calibration.rms_px;
        d["pixel_sigma_px"] = r.calibration.sigma_px;
        d["n_points"] = r.calibration.n_points;
        d["degrees_of_freedom"] = r.calibration.degrees_of_freedom;
        d["intrinsics"] = py::cast(r).attr("intrinsics");
        d["intrinsics_std_dev"] = py::cast(r).attr("intrinsics_std_dev");
        d["verdict_severity"] = SeverityName(r.verdict.severity());
        d["verdict_headline"] = r.verdict.headline;
        py::list views;
        const Table table = CalibrationViewCells(r.calibration);
        for (const auto& row : table.rows) views.append(RowDict(table.columns, row));
        d["views"] = views;
        return d;
      }, "model, image_size, rms_px, pixel_sigma_px, n_points, degrees_of_freedom, intrinsics, intrinsics_std_dev, "
         "verdict_severity, verdict_headline, views (as dicts)")
      .def(py::pickle(&CalibrationState, &CalibrationFromState))
      .def("__repr__", &CalibrationRepr);
}

}  // namespace

void BindCalibration(py::module_& m) {
  BindFindingAndView(m);
  CalibrationClass cls(m, "Calibration", "Intrinsics with their covariance, every view's pose and residuals, and the verdict.");
  AddSolution(cls);
  AddOutputs(cls);
  BindOptions(m, "CalibrateOptions", CalibrateOptionFields(),
              "The options of calibrate, one property per field (the CLI's flags are the same names with '-' and "
              "without the unit: pixel_sigma_px is --pixel-sigma).");
  BindOptions(m, "VerdictOptions", VerdictOptionFields(),
              "The thresholds of calibrate's verdict, one property per field (the CLI's flags as for "
              "CalibrateOptions: max_relative_sigma_percent is --max-relative-sigma).");
  m.def("calibrate", &CalibrateBinding, py::arg("target"), py::arg("images") = py::none(), py::kw_only(),
        py::arg("corners") = py::none(), py::arg("views") = py::none(), py::arg("image_size") = py::none(),
        py::arg("options") = py::none(), py::arg("verdict") = py::none(), py::arg("threads") = 0,
        py::arg("detector") = "auto",
        "`p4pcal calibrate`: intrinsics and their covariance from images (paths, directories or globs), a corners "
        "file in mrcal's format (with image_size=(width, height) px), or views (a list of pixel arrays as detect "
        "returns them, (n, 2) or cv2's (n, 1, 2); None for a view without detection; with image_size). model: "
        "pinhole, opencv4, opencv5, opencv8, kb4, ds or splined[:O:NX:NY:FOV] (from spline_start, e.g. kb4 for a "
        "fisheye). options: a CalibrateOptions; any of its fields may also be given as a keyword (model=, fix=, "
        "outlier_sigma=, pixel_sigma_px= (None: estimated), working_range_mm=, keep_duplicates=, ...), over "
        "options. verdict: a VerdictOptions, its fields also as keywords (max_uncertainty_px > 0: the verdict fails "
        "above it; max_relative_sigma_percent, significance, ...). threads: detection's (0: every core). The "
        "result's verdict says whether it is good enough. Ctrl-C stops it (KeyboardInterrupt).");
}

}  // namespace p4pcal::python
