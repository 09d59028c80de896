// SPDX-License-Identifier: Apache-2.0
// p4pcal.Camera, load_camera, diff.
#include <limits>

#include "binding.h"
#include "p4pcal/analysis/projection_diff.h"
#include "p4pcal/base/io.h"

namespace p4pcal::python {
namespace {

Eigen::Matrix3d CameraMatrix(const Intrinsics& i) {
  Eigen::Matrix3d k;
  k << i.fx_px, 0, i.cx_px, 0, i.fy_px, i.cy_px, 0, 0, 1;
  return k;
}

Camera FromOpenCv(const py::object& k, const py::object& dist, const py::object& image_size, bool fisheye) {
  const Eigen::Matrix3d camera_matrix = MatrixArg(k, "K", 3, 3);
  const Eigen::MatrixXd coefficients = MatrixArg(dist, fisheye ? "D" : "dist", 1, -1);
  const std::vector<double> d(coefficients.data(), coefficients.data() + coefficients.size());
  const Eigen::MatrixXd size = MatrixArg(image_size, "image_size", 1, 2);
  const int width = static_cast<int>(size(0)), height = static_cast<int>(size(1));
  if (!(size(0) >= 1 && size(1) >= 1) || width != size(0) || height != size(1)) {
    InvalidArgument("image_size: expected (width, height) in px, whole and positive, got (" + FormatNumber(size(0)) +
                    ", " + FormatNumber(size(1)) + ")");
  }
  return Camera{{Take(fisheye ? IntrinsicsFromOpenCvFisheye(camera_matrix, d, width, height)
                              : IntrinsicsFromOpenCv(camera_matrix, d, width, height)),
                 std::nullopt, std::nullopt}};
}

// A projection diff as a dict: the judgement and, per map, its grids as arrays (rows x cols).
py::dict DiffDict(const ProjectionDiff& diff) {
  py::dict out;
  // Without both covariances nothing can be judged: None, not True.
  out["consistent"] = diff.with_uncertainty ? py::object(py::bool_(diff.consistent)) : py::object(py::none());
  out["with_uncertainty"] = diff.with_uncertainty;
  out["summary"] = diff.summary;
  py::list maps;
  for (const ProjectionDiffMap& m : diff.maps) {
    using Grid = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Grid dx(m.rows, m.cols), dy(m.rows, m.cols);
    for (int i = 0; i < m.rows * m.cols; ++i) {
      dx(i / m.cols, i % m.cols) = m.difference_px[i](0);
      dy(i / m.cols, i % m.cols) = m.difference_px[i](1);
    }
    py::dict g;
    g["range_mm"] = m.range_mm;
    g["dx_px"] = dx;
    g["dy_px"] = dy;
    g["sigma_px"] = Grid(Eigen::Map<const Grid>(m.sigma_px.data(), m.rows, m.cols));
    g["sigmas"] = Grid(Eigen::Map<const Grid>(m.sigmas.data(), m.rows, m.cols));
    g["pixels_px"] = PointsArray(m.pixels_px);
    g["median_px"] = m.median_px;
    g["max_px"] = m.max_px;
    g["sigmas_p95"] = m.sigmas_p95;
    maps.append(g);
  }
  out["maps"] = maps;
  return out;
}

py::dict Diff(const py::object& a_arg, const py::object& b_arg, const py::object& range_mm, const py::object& grid,
              const py::object& max_sigmas) {
  const Camera a = CameraArg(a_arg), b = CameraArg(b_arg);
  ProjectionDiffOptions options;
  options.range_mm = NumberArg(range_mm, "range_mm", 0, -1, "a range >= 0 mm (0: infinity only)");
  const Eigen::MatrixXd cells = MatrixArg(grid, "grid", 1, 2);
  for (int k = 0; k < 2; ++k) {
    if (!(cells(k) >= 2 && cells(k) <= 1000) || cells(k) != std::floor(cells(k))) {
      InvalidArgument("grid: expected (cols, rows), whole numbers of cells from 2 to 1000, got (" +
                      FormatNumber(cells(0)) + ", " + FormatNumber(cells(1)) + ")");
    }
  }
  options.cols = static_cast<int>(cells(0));
  options.rows = static_cast<int>(cells(1));
  options.max_sigmas = NumberArg(max_sigmas, "max_sigmas", 0, -1, "a positive number of standard deviations");
  std::optional<Eigen::MatrixXd> ca, cb;
  if (const std::optional<IntrinsicsCovariance> c = a.Covariance()) ca = Eigen::MatrixXd(*c);
  if (const std::optional<IntrinsicsCovariance> c = b.Covariance()) cb = Eigen::MatrixXd(*c);
  return DiffDict(Take(Interruptible::Run([&](const CancelFlag* cancel) {
    options.cancel = cancel;
    return DiffProjections(a.intrinsics(), ca ? &*ca : nullptr, b.intrinsics(), cb ? &*cb : nullptr, options);
  })));
}

std::string CameraRepr(const Camera& c) {
  const Intrinsics& i = c.intrinsics();
  return "<p4pcal.Camera " + std::to_string(i.width_px) + "x" + std::to_string(i.height_px) + " " +
         LensModelName(i.lens) + " fx=" + FormatNumber(i.fx_px, 8) + " fy=" + FormatNumber(i.fy_px, 8) +
         " cx=" + FormatNumber(i.cx_px, 8) + " cy=" + FormatNumber(i.cy_px, 8) +
         (c.file.calibration ? " calibrated" : "") + ">";
}

py::dict CameraDict(const Camera& c) {
  const Intrinsics& i = c.intrinsics();
  py::dict d;
  d["image_size"] = std::make_pair(i.width_px, i.height_px);
  d["lens"] = LensModelName(i.lens);
  d["K"] = py::cast(CameraMatrix(i));
  d["dist"] = i.lens == LensModel::kSplined ? py::none() : py::cast(OpenCvDistortionCoefficients(i));
  d["splined_model"] = i.spline ? py::cast(i.spline->model.Name()) : py::none();
  d["intrinsics_names"] = c.file.calibration ? py::cast(c.file.calibration->intrinsics_names) : py::none();
  d["intrinsics_covariance"] =
      c.file.calibration ? py::cast(c.file.calibration->intrinsics_covariance) : py::none();
  return d;
}

using CameraClass = py::class_<Camera>;

// Camera(path), from_opencv, from_opencv_fisheye, and pickling.
void AddMaking(CameraClass& cls) {
  cls.def(py::init([](const py::object& path) { return CameraFromFile(path, "path"); }),
           py::arg("path"), "Camera(path): as p4pcal.load_camera(path); a camera file's path (str) is taken wherever a "
           "Camera is")
      .def_static("from_opencv", [](const py::object& k, const py::object& dist, const py::object& size) {
        return FromOpenCv(k, dist, size, false);
      }, py::arg("K"), py::arg("dist"), py::arg("image_size"),
         "Camera.from_opencv(K, dist, image_size): K the 3 x 3 camera matrix [fx 0 cx; 0 fy cy; 0 0 1] (px), dist "
         "OpenCV's 4, 5, 8 (or 12, 14 with zero tail) distortion coefficients, image_size (width, height) px.")
      .def_static("from_opencv_fisheye", [](const py::object& k, const py::object& d, const py::object& size) {
        return FromOpenCv(k, d, size, true);
      }, py::arg("K"), py::arg("D"), py::arg("image_size"),
         "Camera.from_opencv_fisheye(K, D, image_size): a Kannala-Brandt lens as cv::fisheye has it: K the 3 x 3 "
         "camera matrix (px), D its 4 coefficients k1 k2 k3 k4, image_size (width, height) px.")
      // Pickled as its OpenCV camera file (17 digits, with the calibration record), so that Dask
      // and multiprocessing send cameras to their workers.
      .def(py::pickle(
          [](const Camera& c) {
            const CameraCalibrationInfo* info = c.file.calibration ? &*c.file.calibration : nullptr;
            return py::make_tuple(OpenCvCameraYaml(c.intrinsics(), info));
          },
          [](const py::tuple& state) {
            return Camera{Take(ParseCameraFileWithCalibration(StringArg(state[0], "state"), "a pickled camera"))};
          }));
}

}  // namespace

void BindCamera(py::module_& m) {
  CameraClass cls(m, "Camera", "A camera's intrinsics, px: OpenCV's pinhole model with distortion, or a fisheye lens (lens).");
  AddMaking(cls);
  cls.def_property_readonly("lens", [](const Camera& c) { return LensModelName(c.intrinsics().lens); },
                             "the lens model: brown_conrady, kannala_brandt (cv::fisheye's), double_sphere or splined_stereographic")
      .def_property_readonly("K", [](const Camera& c) { return CameraMatrix(c.intrinsics()); },
                             "3 x 3 camera matrix, px")
      .def_property_readonly("dist", [](const Camera& c) {
        if (c.intrinsics().lens == LensModel::kSplined) {
          InvalidArgument("a splined lens has no OpenCV coefficients (OpenCV cannot project it): use Camera.project");
        }
        const std::vector<double> d = OpenCvDistortionCoefficients(c.intrinsics());
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(d.data(), d.size()));
      }, "the lens's coefficients (unitless): OpenCV's k1 k2 p1 p2 k3 (and k4 k5 k6 when not all zero); "
         "cv::fisheye's k1 k2 k3 k4 (kannala_brandt); xi alpha (double_sphere); a splined lens raises ValueError")
      .def_property_readonly("image_size", [](const Camera& c) {
        return std::make_pair(c.intrinsics().width_px, c.intrinsics().height_px);
      }, "(width, height), px")
      .def_property_readonly("intrinsics_names", [](const Camera& c) {
        return c.file.calibration ? c.file.calibration->intrinsics_names : std::vector<std::string>{};
      }, "names of the calibrated parameters, in the covariance's order (empty without a calibration)")
      .def_property_readonly("intrinsics_std_dev", [](const Camera& c) -> py::object {
        if (!c.file.calibration) return py::none();
        return py::cast(Eigen::VectorXd(c.file.calibration->StdDev()));
      }, "1-sigma of the calibrated intrinsics in intrinsics_names order (px, unitless), or None")
      .def_property_readonly("intrinsics_covariance", [](const Camera& c) -> py::object {
        if (!c.file.calibration) return py::none();
        return py::cast(c.file.calibration->intrinsics_covariance);
      }, "covariance of the calibrated intrinsics in intrinsics_names order (px^2, unitless), or None")
      .def("save", [](const Camera& c, const py::object& path) {
        const CameraCalibrationInfo* info = c.file.calibration ? &*c.file.calibration : nullptr;
        Check(SaveCameraFile(StringArg(path, "path"), c.intrinsics(), info));
      }, py::arg("path"), "Writes an OpenCV FileStorage YAML camera file (with the calibration record), atomically.")
      .def("project", [](const Camera& c, const py::object& points) {
        const Eigen::MatrixXd x = MatrixArg(points, "points_camera", -1, 3);
        const CameraProjection projection(c.intrinsics());
        Eigen::MatrixXd pixels(x.rows(), 2);
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
          Eigen::Vector2d q;
          if (!projection.Project(x.row(i).transpose(), &q)) q.setConstant(std::numeric_limits<double>::quiet_NaN());
          pixels.row(i) = q.transpose();
        }
        return pixels;
      }, py::arg("points_camera"),
           "project(points_camera) -> (N, 2) pixels (px, OpenCV's convention) of (N, 3) points in the camera frame, "
           "NaN where the model does not image a point")
      .def("to_dict", &CameraDict, "image_size, lens, K, dist (None: splined), splined_model, intrinsics_names, intrinsics_covariance (None uncalibrated)")
      .def("__repr__", &CameraRepr);
  m.def("load_camera", [](const py::object& path) { return CameraFromFile(path, "path"); }, py::arg("path"),
        "load_camera(path) -> Camera: an OpenCV FileStorage YAML (with p4pcal calibrate's covariance when present), "
        "a ROS camera_info YAML, a Kalibr camchain (cam0), a Basalt calibration, an mrcal .cameramodel or p4pcal's own camera YAML, as `p4pcal pose --camera` reads.");
  m.def("diff", &Diff, py::arg("a"), py::arg("b"), py::kw_only(), py::arg("range_mm") = 0.0,
        py::arg("grid") = py::make_tuple(32, 24), py::arg("max_sigmas") = 3.0,
        "`p4pcal diff`: are two calibrations (p4pcal.Camera or camera file paths) of one camera the same? Their "
        "projection difference "
        "over a grid of cells (cols, rows) with the best-fitting rotation (at infinity; and rotation and translation "
        "at range_mm > 0, mm) taken out, in px and, when both carry a covariance, in units of its uncertainty. Returns "
        "a dict: consistent (None when either carries no covariance: nothing to judge), with_uncertainty, summary, and maps (per range: dx_px, dy_px, sigma_px, sigmas as rows x "
        "cols arrays, pixels_px, median_px, max_px, sigmas_p95).");
}

}  // namespace p4pcal::python
