// SPDX-License-Identifier: Apache-2.0
// Private to the Python module: what its concept files (camera.cc, target.cc, pose.cc,
// detection.cc, calibration.cc, next_view.cc, design.cc) share. The conventions of every file:
//   - a failed Status is raised as p4pcal.Error of its kind (errors.cc): InvalidInputError is
//     also a ValueError, MissingFileError a FileNotFoundError, FileError an OSError;
//   - arguments are converted here (arguments.cc), never by hand in a binding: arrays as numpy
//     holds them (cv2's shapes, any real dtype, any strides), strings without NUL, numbers with
//     a message in Python's words;
//   - every call that can take long runs through Interruptible (Ctrl-C is KeyboardInterrupt
//     within a tenth of a second of the library's next item);
//   - tables are the library's own cells (formats/table.h): lists of bound rows, or columns.
#pragma once

#include <memory>
#include <typeinfo>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/cancel.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/design_file.h"
#include "p4pcal/formats/table.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal::python {

namespace py = pybind11;

// ---- errors.cc ---------------------------------------------------------------------------------

// A failed Status on its way to Python, raised as the exception class of its kind.
struct StatusError : std::exception {
  explicit StatusError(Status s) : status(std::move(s)) {}
  const char* what() const noexcept override { return status.message().c_str(); }
  Status status;
};
// A failed detection: p4pcal.DetectionError with `status` and `reason`.
struct DetectionFailure : std::exception {
  DetectionFailure(std::string status_name, std::string why)
      : status(std::move(status_name)), reason(std::move(why)), text(status + ": " + reason) {}
  const char* what() const noexcept override { return text.c_str(); }
  std::string status, reason, text;
};

inline void Check(const Status& status) {
  if (!status.ok()) throw StatusError(status);
}
template <typename T>
T Take(StatusOr<T>&& value) {
  Check(value.status());
  return std::move(value).value();
}
// An invalid argument (p4pcal.InvalidInputError, a ValueError) named by the caller.
[[noreturn]] inline void InvalidArgument(const std::string& message) { throw StatusError(Status::Error(message)); }

void BindErrors(py::module_& m);

// ---- interrupt.cc -------------------------------------------------------------------------------

// Runs `work(cancel)` on a worker thread with the GIL released while this thread watches for
// signals every 0.1 s; on Ctrl-C it sets the flag, waits for the library to stop at its next item,
// and raises KeyboardInterrupt (or whatever the signal handler raised). `work` touches no Python
// object.
class Interruptible {
 public:
  template <typename F>
  static auto Run(F work) {
    using Result = decltype(work(static_cast<const CancelFlag*>(nullptr)));
    std::optional<Result> result;
    RunErased([&](const CancelFlag* cancel) { result.emplace(work(cancel)); });
    return std::move(*result);
  }

 private:
  static void RunErased(const std::function<void(const CancelFlag*)>& work);
};

// ---- arguments.cc -------------------------------------------------------------------------------

// Points as n x 2 (or n x 3) float64 from what numpy and cv2 users hold: (n, k), (n, 1, k),
// (1, n, k) or a flat (2,) for one point; any real dtype, any strides (a list of pairs too). A
// complex, string or object array is a TypeError, a wrong shape a ValueError naming `name`.
Eigen::MatrixXd PointsArg(const py::handle& object, const std::string& name, int k = 2);
std::vector<Eigen::Vector2d> PixelsArg(const py::handle& object, const std::string& name);
// A matrix of fixed shape (rows, cols; -1 any), same rules; a 1-D array is one row when rows == 1.
Eigen::MatrixXd MatrixArg(const py::handle& object, const std::string& name, long rows, long cols);
// A string, bytes or os.PathLike without an embedded NUL (a TypeError names `name` otherwise).
std::string StringArg(const py::handle& object, const std::string& name);
// One path or a sequence of paths (directories and glob patterns are expanded by the library).
std::vector<std::string> PathsArg(const py::handle& paths, const std::string& name);
// threads: 0 (every core) to 256.
int ThreadsArg(const py::handle& threads);
// A whole number in [min, max] (a Python int or a numpy integer, not a bool), Python's words in the
// message, the range said (pybind11's own conversion answers "incompatible function arguments").
long long IntegerArg(const py::handle& value, const std::string& name, long long min, long long max);
// detector: "auto", "sb" or "classic" (the checkerboard detector).
ChessboardDetector DetectorArg(const py::handle& detector);
// pixel_sigma: a positive number of px, or None (estimated: 0).
double PixelSigmaArg(const py::handle& value);
// A finite number in [min, max] (max < min: no upper bound), Python's words in the message.
double NumberArg(const py::handle& value, const std::string& name, double min, double max, const std::string& meaning);
// An image as detection takes it (8-bit gray or BGR), from a uint8 or uint16 array, gray, BGR or
// BGRA; None is a TypeError asking whether cv2.imread failed; more pixels than the CLI takes is
// a ValueError before anything is copied.
struct ImageArgument {
  py::array pixels;  // contiguous uint8, kept alive while `mat` is used
  int rows = 0, cols = 0, channels = 1;
};
ImageArgument ImageArg(const py::handle& image);
std::string ShapeText(const py::array& a);
// Points out: n x 2 (numpy's float64 through pybind11's Eigen caster).
Eigen::MatrixXd PointsArray(const std::vector<Eigen::Vector2d>& points);

// ---- the bound values ---------------------------------------------------------------------------

struct Camera {
  CameraFile file;
  const Intrinsics& intrinsics() const { return file.camera; }
  std::optional<IntrinsicsCovariance> Covariance() const {
    if (!file.calibration) return std::nullopt;
    return file.calibration->FullCovariance();
  }
};
struct Target {
  PlanarTarget target;
  std::string spec;       // what made it; empty: a design's, not picklable
  std::string file_text;  // when `spec` names a file: its text as parsed (pickled with the spec)
};
struct Design {
  SystemDesign design;
};
// One image's (or one set of pixels') pose with its uncertainty.
struct PoseResult {
  ImagePose pose;
  bool ok() const { return pose.ok(); }
  void RequireOk() const;
};
struct CalibrationResult {
  Calibration calibration;
  PlanarTarget target;
  Verdict verdict;
  std::vector<CalibrationView> views;  // as given, for pickling (the calibration holds its solve state)
  CalibrateOptions options;
  // The rest of what made it, for pickling (calibration_state.cc): the target as given, the verdict's options.
  std::string target_spec, target_file_text;
  VerdictOptions verdict_options;
};

// calibrate's and calibrate_rig's keywords (calibration.cc): each to the table that has it, the
// calibration's options or the verdict's; an unknown keyword lists both tables' names.
void ApplyCalibrationKeywords(const py::kwargs& overrides, const char* function, CalibrateOptions* options,
                              VerdictOptions* verdict_options);

// ---- calibration_state.cc -----------------------------------------------------------------------

// Calibrates `views` (one solve thread: the same numbers at any thread count) and judges the
// result; Ctrl-C stops it.
CalibrationResult SolveCalibration(const Target& target, int width_px, int height_px, std::vector<CalibrationView> views,
                                   const CalibrateOptions& options, const VerdictOptions& verdict_options);
// A Calibration pickles as what made it (the target's spec and text, the image size, the views,
// the options) and unpickles by calibrating again: the same result, bit for bit, in a fraction of
// the detection's time, where the alternative (every field of the result and its views) would
// have to follow each field added to them.
py::tuple CalibrationState(const CalibrationResult& r);
CalibrationResult CalibrationFromState(const py::tuple& state);

}  // namespace p4pcal::python

// ---- never-initialised instances ----------------------------------------------------------------
// pybind11 hands a method an instance whose __init__ never ran (Target.__new__(Target), a pickle's
// NEWOBJ without its state, a __setstate__ that raised) as freshly allocated, never constructed
// memory: garbage or SIGSEGV. Every bound class's caster refuses such an instance with a TypeError
// before the method sees it (P4PCAL_INITIALISED_CASTER below, one line per bound class; the
// constructors and __setstate__ take the instance by value_and_holder, not through this caster).
namespace p4pcal::python {
void RequireInitialised(py::handle object, const std::type_info& type);  // errors.cc
template <typename T>
class InitialisedCaster : public py::detail::type_caster_base<T> {
 public:
  bool load(py::handle src, bool convert) {
    RequireInitialised(src, typeid(T));
    return py::detail::type_caster_base<T>::load(src, convert);
  }
};
}  // namespace p4pcal::python
#define P4PCAL_INITIALISED_CASTER(...)                                                             \
  namespace pybind11::detail {                                                                    \
  template <>                                                                                     \
  class type_caster<__VA_ARGS__> : public p4pcal::python::InitialisedCaster<__VA_ARGS__> {};      \
  }
P4PCAL_INITIALISED_CASTER(p4pcal::python::Camera)
P4PCAL_INITIALISED_CASTER(p4pcal::python::Target)
P4PCAL_INITIALISED_CASTER(p4pcal::python::Design)
P4PCAL_INITIALISED_CASTER(p4pcal::python::PoseResult)
P4PCAL_INITIALISED_CASTER(p4pcal::python::CalibrationResult)
P4PCAL_INITIALISED_CASTER(p4pcal::Finding)

namespace p4pcal::python {

// A Target, or a target spec (str: a spec string or a target file's path), for `target`; a Camera,
// or a camera file's path, for `camera` (arguments.cc). A TypeError for anything else.
Target TargetArg(const py::handle& object);
// The target a spec string or a target file's path makes; a file is read once, and its text kept
// (a pickled Target is the target parsed here, wherever it is unpickled).
Target TargetFromSpec(const std::string& spec);
// A pickled target's: the spec and the file text it was parsed from (empty: a spec string).
Target TargetFromState(const std::string& spec, const std::string& file_text);
Camera CameraArg(const py::handle& object);
Camera CameraFromFile(const py::handle& path, const std::string& name);  // load_camera's reading

// ---- tables.h: the library's tables as bound rows or numpy columns -------------------------------

// ---- the concept files --------------------------------------------------------------------------

void BindCamera(py::module_& m);       // camera.cc: Camera, load_camera, diff
void BindTarget(py::module_& m);       // target.cc: Target, target
void BindPose(py::module_& m);         // pose.cc: Pose, estimate_pose, pose_images
void BindDetection(py::module_& m);    // detection.cc: detect
void BindCalibration(py::module_& m);  // calibration.cc: Calibration, CalibrationView, calibrate
void BindNextView(py::module_& m);     // next_view.cc: next_view
void BindDesign(py::module_& m);       // design.cc: Design, budget, simulate and their rows
void BindRig(py::module_& m);          // rig.cc: Rig, calibrate_rig, load_rig, triangulate

}  // namespace p4pcal::python
