// SPDX-License-Identifier: Apache-2.0
// Arguments from what Python users hold (binding.h says the rules).
#include <algorithm>
#include <cmath>

#include "binding.h"
#include "options.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/run_control.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/target_spec.h"

namespace p4pcal::python {
namespace {

std::string TypeName(const py::handle& object) { return py::str(py::type::handle_of(object).attr("__name__")); }

[[noreturn]] void WrongType(const std::string& message) { throw py::type_error(message); }

// numpy's array of `object` (no copy when it is one), refusing what holds no real numbers.
py::array RealArray(const py::handle& object, const std::string& name) {
  if (object.is_none()) WrongType(name + ": expected an array of numbers, got None");
  const py::array a = py::module_::import("numpy").attr("asarray")(object);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    WrongType(name + ": expected an array of real numbers, got dtype " + std::string(py::str(a.dtype())));
  }
  return a;
}

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// float64, C order (a copy only when the dtype or the strides differ), through pybind11's caster.
Eigen::MatrixXd AsMatrix(const py::array& a, long rows, long cols) {
  const py::array reshaped = a.attr("reshape")(rows, cols);
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  return Array::ensure(reshaped).cast<RowMajor>();
}

}  // namespace

std::string ShapeText(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) text += (i ? ", " : "") + std::to_string(a.shape(i));
  return text + (a.ndim() == 1 ? ",)" : ")");
}

Eigen::MatrixXd PointsArg(const py::handle& object, const std::string& name, int k) {
  const py::array a = RealArray(object, name);
  // (n, k); cv2's (n, 1, k) and (1, n, k).
  long n = -1;
  if (a.ndim() == 2 && a.shape(1) == k) n = static_cast<long>(a.shape(0));
  if (a.ndim() == 3 && a.shape(2) == k && (a.shape(1) == 1 || a.shape(0) == 1)) {
    n = static_cast<long>(a.shape(0) * a.shape(1));
  }
  if (n < 1) {
    throw py::value_error(name + ": expected " + std::to_string(k) + " numbers per point, as (n, " + std::to_string(k) +
                          "), (n, 1, " + std::to_string(k) + ") or (1, n, " + std::to_string(k) +
                          "), got shape " + ShapeText(a));
  }
  return AsMatrix(a, n, k);
}

Eigen::MatrixXd PointsArray(const std::vector<Eigen::Vector2d>& points) {
  Eigen::MatrixXd m(points.size(), 2);
  for (size_t i = 0; i < points.size(); ++i) m.row(i) = points[i].transpose();
  return m;
}

std::vector<Eigen::Vector2d> PixelsArg(const py::handle& object, const std::string& name) {
  const Eigen::MatrixXd m = PointsArg(object, name, 2);
  std::vector<Eigen::Vector2d> pixels(m.rows());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    pixels[i] = m.row(i).transpose();
    // (NaN, NaN) is a point not seen (detect's rows); anything else not finite is no pixel (the
    // CLI's corners file refuses it too), and would be dropped as not seen.
    const bool unseen = std::isnan(pixels[i](0)) && std::isnan(pixels[i](1));
    if (!unseen && !pixels[i].allFinite()) {
      InvalidArgument(name + "[" + std::to_string(i) + "]: (" + FormatNumber(pixels[i](0)) + ", " +
                      FormatNumber(pixels[i](1)) + ") is not a pixel (a point not seen is (nan, nan))");
    }
  }
  return pixels;
}

Eigen::MatrixXd MatrixArg(const py::handle& object, const std::string& name, long rows, long cols) {
  const py::array a = RealArray(object, name);
  long r = 0, c = 0;
  if (a.ndim() == 2) {
    r = static_cast<long>(a.shape(0));
    c = static_cast<long>(a.shape(1));
  } else if (a.ndim() == 1 && rows == 1) {
    r = 1;
    c = static_cast<long>(a.shape(0));
  }
  const auto fits = [](long n, long want) { return want < 0 || n == want; };
  if (r == 0 || c == 0 || !fits(r, rows) || !fits(c, cols)) {
    const std::string want = (rows < 0 ? std::string("n") : std::to_string(rows)) + " x " +
                             (cols < 0 ? std::string("m") : std::to_string(cols));
    throw py::value_error(name + ": expected an array of " + want + " numbers, got shape " + ShapeText(a));
  }
  return AsMatrix(a, r, c);
}

std::string StringArg(const py::handle& object, const std::string& name) {
  py::object text = py::reinterpret_borrow<py::object>(object);
  if (!py::isinstance<py::str>(text) && !py::isinstance<py::bytes>(text)) {
    if (!py::hasattr(text, "__fspath__")) WrongType(name + ": expected a str, got " + TypeName(object));
    text = py::module_::import("os").attr("fspath")(text);
  }
  const std::string value = py::isinstance<py::bytes>(text) ? std::string(text.cast<py::bytes>())
                                                             : text.cast<std::string>();
  if (value.find('\0') != std::string::npos) {
    throw py::value_error(name + ": contains a NUL character (" + std::string(py::repr(text)) + ")");
  }
  return value;
}

std::vector<std::string> PathsArg(const py::handle& paths, const std::string& name) {
  if (paths.is_none()) WrongType(name + ": expected a path or a list of paths, got None");
  if (py::isinstance<py::str>(paths) || py::isinstance<py::bytes>(paths) || py::hasattr(paths, "__fspath__")) {
    return {StringArg(paths, name)};
  }
  if (!py::isinstance<py::iterable>(paths)) WrongType(name + ": expected a path or a list of paths, got " + TypeName(paths));
  std::vector<std::string> list;
  for (const py::handle& p : paths) list.push_back(StringArg(p, name + "[" + std::to_string(list.size()) + "]"));
  return list;
}

double NumberArg(const py::handle& value, const std::string& name, double min, double max, const std::string& meaning) {
  if (value.is_none() || py::isinstance<py::str>(value) || py::isinstance<py::bool_>(value) ||
      !py::hasattr(value, "__float__")) {
    WrongType(name + ": expected " + meaning + ", got " + (value.is_none() ? std::string("None") : TypeName(value) + " " +
                                                           std::string(py::repr(value))));
  }
  const double x = value.cast<double>();
  if (!std::isfinite(x) || x < min || (max >= min && x > max)) {
    throw StatusError(Status::Error(name + ": expected " + meaning + ", got " + FormatNumber(x)));
  }
  return x;
}

long long IntegerArg(const py::handle& value, const std::string& name, long long min, long long max) {
  const std::string range = std::to_string(min) + " to " + std::to_string(max);
  if (value.is_none() || py::isinstance<py::bool_>(value) || !py::hasattr(value, "__index__")) {
    WrongType(name + ": expected a whole number from " + range + ", got " +
              (value.is_none() ? std::string("None") : TypeName(value) + " " + std::string(py::repr(value))));
  }
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long x = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || x < min || x > max) {
    InvalidArgument(name + ": expected a whole number from " + range + ", got " + std::string(py::str(index)));
  }
  return x;
}

int ThreadsArg(const py::handle& value) {
  return ThreadsOrEveryCore(static_cast<int>(IntegerArg(value, "threads", 0, kMaxThreads)));  // 0: every core
}

ChessboardDetector DetectorArg(const py::handle& detector) {
  DetectOptions options;  // through the table's field: its parse, and the message the CLI gives
  SetField(*FindField(DetectOptionFields(), "detector"), detector, &options);
  return options.detector;
}

Target TargetArg(const py::handle& object) {
  if (py::isinstance<Target>(object)) return object.cast<Target>();
  if (!py::isinstance<py::str>(object) && !py::hasattr(object, "__fspath__")) {
    WrongType("target: expected a p4pcal.Target or a target spec (str), got " + TypeName(object));
  }
  return TargetFromSpec(StringArg(object, "target"));
}

Target TargetFromSpec(const std::string& spec) {
  if (!NamesTargetFile(spec)) return Target{Take(ParseTargetSpec(spec)), spec, ""};
  StatusOr<std::string> text = ReadFile(spec);
  if (!text.ok()) return Target{Take(ParseTargetSpec(spec)), spec, ""};  // ParseTargetSpec's error names it
  return Target{Take(ParseTargetFile(*text, spec)), spec, *text};
}

Target TargetFromState(const std::string& spec, const std::string& file_text) {
  if (file_text.empty()) return Target{Take(ParseTargetSpec(spec)), spec, ""};
  return Target{Take(ParseTargetFile(file_text, spec)), spec, file_text};
}

Camera CameraArg(const py::handle& object) {
  if (py::isinstance<Camera>(object)) return object.cast<Camera>();
  if (!py::isinstance<py::str>(object) && !py::hasattr(object, "__fspath__")) {
    WrongType("camera: expected a p4pcal.Camera or a camera file's path (str), got " + TypeName(object));
  }
  return CameraFromFile(object, "camera");
}

Camera CameraFromFile(const py::handle& path, const std::string& name) {
  return Camera{Take(LoadCameraFileWithCalibration(StringArg(path, name)))};
}

double PixelSigmaArg(const py::handle& value) {
  if (value.is_none()) return 0.0;
  const char* meaning = "a positive number of px, or None (estimated from the residuals)";
  const double sigma = NumberArg(value, "pixel_sigma", 0.0, -1, meaning);  // the library checks its range
  if (sigma == 0) throw StatusError(Status::Error(std::string("pixel_sigma: expected ") + meaning + ", got 0"));
  return sigma;
}

ImageArgument ImageArg(const py::handle& image) {
  if (image.is_none()) WrongType("image is None (did cv2.imread fail?)");
  const py::array a = py::module_::import("numpy").attr("asarray")(image);
  const bool u8 = a.dtype().is(py::dtype::of<uint8_t>()), u16 = a.dtype().is(py::dtype::of<uint16_t>());
  if (!u8 && !u16) WrongType("image: expected a uint8 or uint16 array, got dtype " + std::string(py::str(a.dtype())));
  const py::ssize_t channels = a.ndim() == 3 ? a.shape(2) : 1;
  if (!(a.ndim() == 2 || (a.ndim() == 3 && (channels == 1 || channels == 3 || channels == 4)))) {
    throw py::value_error("image: expected height x width (gray) or height x width x 3 (BGR) or x 4 (BGRA), got shape " +
                          ShapeText(a));
  }
  // The CLI's cap, before anything is copied (a broadcast view of 70000 x 70000 holds one value).
  const long long pixels = static_cast<long long>(a.shape(0)) * a.shape(1);
  if (a.shape(0) < 1 || a.shape(1) < 1 || pixels > kMaxImagePixels) {
    throw StatusError(Status::Error("image: " + std::to_string(a.shape(1)) + " x " + std::to_string(a.shape(0)) +
                                    " px; at least 1 x 1 and at most " + std::to_string(kMaxImagePixels) + " pixels"));
  }
  ImageArgument out;
  out.rows = static_cast<int>(a.shape(0));
  out.cols = static_cast<int>(a.shape(1));
  out.channels = static_cast<int>(channels);
  if (u8) {
    out.pixels = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
    return out;
  }
  // 16 bits: scaled by the image's largest value to 8 (a 10-, 12- or 16-bit sensor alike).
  const auto source = py::array_t<uint16_t, py::array::c_style | py::array::forcecast>::ensure(a);
  py::array_t<uint8_t> scaled(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
  const uint16_t* in = source.data();
  uint8_t* result = scaled.mutable_data();
  const size_t n = static_cast<size_t>(source.size());
  const uint16_t top = n ? *std::max_element(in, in + n) : 0;
  for (size_t i = 0; i < n; ++i) result[i] = top ? static_cast<uint8_t>((in[i] * 255u + top / 2) / top) : 0;
  out.pixels = scaled;
  return out;
}

}  // namespace p4pcal::python
