// SPDX-License-Identifier: Apache-2.0
// p4pcal.detect: a target's pixels in an image (a numpy array or a file).
#include <sys/stat.h>

#include <opencv2/core.hpp>

#include "binding.h"
#include "options.h"
#include "p4pcal/vision/detect.h"

namespace p4pcal::python {
namespace {

bool IsPath(const py::handle& object) {
  return py::isinstance<py::str>(object) || py::isinstance<py::bytes>(object) || py::hasattr(object, "__fspath__");
}

Detection DetectInFile(const std::string& path, const Target& target, const DetectOptions& options) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw StatusError(Status::FileNotFound(path + ": no such file"));
  Detection detection = Interruptible::Run([&](const CancelFlag*) { return DetectTargetInFile(path, target.target, options); });
  if (detection.status == DetectionStatus::kUnreadable) {
    throw StatusError(Status::FileError(path + ": " + detection.message));
  }
  return detection;
}

py::object Detect(const py::object& image, const py::object& target_arg, const py::object& detector, bool return_ids) {
  const Target target = TargetArg(target_arg);
  DetectOptions options;
  options.detector = DetectorArg(detector);
  Detection detection;
  if (IsPath(image)) {
    detection = DetectInFile(StringArg(image, "image"), target, options);
  } else {
    const ImageArgument pixels = ImageArg(image);
    const cv::Mat mat(pixels.rows, pixels.cols, CV_8UC(pixels.channels), const_cast<void*>(pixels.pixels.data()));
    detection = Interruptible::Run([&](const CancelFlag*) { return DetectTarget(mat, target.target, options); });
  }
  if (detection.status != DetectionStatus::kOk) {
    throw DetectionFailure(DetectionStatusName(detection.status), detection.message);
  }
  if (!return_ids) return py::cast(PointsArray(PixelsByTargetPoint(detection, target.target.size())));
  return py::make_tuple(py::array_t<int>(static_cast<py::ssize_t>(detection.ids.size()), detection.ids.data()),
                        PointsArray(detection.pixels));
}

}  // namespace

void BindDetection(py::module_& m) {
  BindOptions(m, "DetectOptions", DetectOptionFields(),
              "The detectors' options, one property per field (the CLI's flags are the same names with '-' and "
              "without the unit: min_window_px is --min-window).");
  m.def("detect", &Detect, py::arg("image"), py::arg("target"), py::arg("detector") = "auto",
        py::arg("return_ids") = false,
        "The target's pixels in an image: n x 2 float64, px, one row per target point in target order; a row "
        "of NaN is a point not seen (ChArUco and AprilGrid boards may be seen in part; estimate_pose and "
        "calibrate take such rows). return_ids=True: (ids, pixels) of the points found only, ids the 0-based "
        "target point ids (OpenCV's ChArUco corner ids, Kalibr's AprilGrid corner ids).\n\n"
        "image: a numpy image, uint8 or uint16 (scaled by its largest value to 8 bits), height x width gray or "
        "height x width x 3 BGR (x 4 BGRA), as cv2.imread returns it; or an image file's path (str or "
        "os.PathLike). detector: checkerboards' auto (classic, then sector-based), sb or classic. Circle centres "
        "are as measured (pass circles=True to estimate_pose to remove their perspective bias). Raises "
        "p4pcal.DetectionError (status, reason) when the target is not found, TypeError for None (a failed "
        "cv2.imread) or a wrong dtype, MissingFileError (a FileNotFoundError) for a path to nothing.");
}

}  // namespace p4pcal::python
