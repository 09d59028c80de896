// SPDX-License-Identifier: Apache-2.0
// p4pcal.Pose, estimate_pose, pose_images.
#include <optional>

#include "binding.h"
#include "options.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/estimators/estimator_names.h"
#include "p4pcal/formats/pose_report.h"
#include "tables.h"

namespace p4pcal::python {

void PoseResult::RequireOk() const {
  if (!ok()) throw StatusError(Status::Error(pose.image + ": " + pose.StatusName() + ": " + pose.message));
}

namespace {

Eigen::Vector3d AttitudeDeg(const Attitude& a) {
  return {DegFromRad(a.azimuth_rad), DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad)};
}
// A q-order (rad, mm) covariance in deg and mm, as every output of p4pcal gives it.
Matrix6d DegreesCovariance(const Matrix6d& q) {
  Vector6d scale;
  scale << DegFromRad(1.0), DegFromRad(1.0), DegFromRad(1.0), 1.0, 1.0, 1.0;
  return scale.asDiagonal() * q * scale.asDiagonal();
}
py::object CovarianceOrNone(const PoseResult& r, const std::optional<Matrix6d>& q) {
  if (!r.ok() || !q) return py::none();
  return py::cast(DegreesCovariance(*q));
}

// The total covariance's quantities, and the image-noise share's (image_pose.h).
std::optional<Matrix6d> Total(const ImagePose& p) {
  return p.covariance ? std::optional<Matrix6d>(p.covariance->quantities) : std::nullopt;
}
std::optional<Matrix6d> PixelsShare(const ImagePose& p) {
  return p.covariance ? std::optional<Matrix6d>(p.estimate.covariance->quantities) : std::nullopt;
}

ImagePoseOptions PoseOptions(const Camera& camera, const py::object& estimator, const py::object& pixel_sigma,
                             bool intrinsics_covariance, const py::object& detector, const py::object& threads) {
  ImagePoseOptions options;
  options.estimator = Take(ParseEstimator(StringArg(estimator, "estimator")));
  options.pixel_sigma_px = PixelSigmaArg(pixel_sigma);
  if (intrinsics_covariance) options.intrinsics_covariance = camera.Covariance();
  options.detect.detector = DetectorArg(detector);
  options.run.threads = ThreadsArg(threads);
  Check(options.Validate());
  return options;
}

PoseResult EstimatePoseBinding(const py::object& camera_arg, const py::object& target_arg, const py::object& pixels,
                               const py::object& estimator, const py::object& pixel_sigma, bool circles,
                               bool intrinsics_covariance) {
  const Camera camera = CameraArg(camera_arg);
  const Target target = TargetArg(target_arg);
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
  const ImagePoseOptions options =
      PoseOptions(camera, estimator, pixel_sigma, intrinsics_covariance, py::str("auto"), py::int_(1));
  PoseResult result{Interruptible::Run([&](const CancelFlag*) {
    return PoseFromDetection(camera.intrinsics(), target.target, std::move(detection), options, "pixels");
  })};
  result.RequireOk();
  return result;
}

py::object PoseImagesBinding(const py::object& camera_arg, const py::object& target_arg, const py::object& paths,
                             const py::object& threads, const py::object& estimator, const py::object& pixel_sigma,
                             const py::object& detector, bool intrinsics_covariance, bool as_columns) {
  const Camera camera = CameraArg(camera_arg);
  const Target target = TargetArg(target_arg);
  ImagePoseOptions options = PoseOptions(camera, estimator, pixel_sigma, intrinsics_covariance, detector, threads);
  const std::vector<std::string> files = Take(ExpandImagePaths(PathsArg(paths, "paths")));
  std::vector<ImagePose> poses = Interruptible::Run([&](const CancelFlag* cancel) {
    options.run.cancel = cancel;
    return EstimateImagePoses(files, camera.intrinsics(), target.target, options);
  });
  if (as_columns) {
    py::list rows;
    for (ImagePose& p : poses) rows.append(PoseResult{std::move(p)});
    return Columns(rows);
  }
  py::list results;
  for (ImagePose& p : poses) results.append(PoseResult{std::move(p)});
  return std::move(results);
}

std::string PoseRepr(const PoseResult& r) {
  const std::string image = r.pose.image.empty() || r.pose.image == "pixels" ? "" : " image=" + r.pose.image;
  if (!r.ok()) return "<p4pcal.Pose" + image + " " + r.pose.StatusName() + ": " + r.pose.message + ">";
  const Eigen::Vector3d a = AttitudeDeg(r.pose.estimate.attitude);
  const Eigen::Vector3d& t = r.pose.estimate.camera_from_target.translation_mm;
  return "<p4pcal.Pose" + image + " attitude_deg=(" + FormatNumber(a(0), 7) + ", " + FormatNumber(a(1), 7) + ", " +
         FormatNumber(a(2), 7) + ") translation_mm=(" + FormatNumber(t(0), 7) + ", " + FormatNumber(t(1), 7) + ", " +
         FormatNumber(t(2), 7) + ")>";
}

const char* kEstimatePoseDoc = R"(The pose camera_from_target (x_camera = R x_target + t) of a planar target from its observed,
distorted pixels, with its covariance: `p4pcal pose` on pixels instead of an image.

  camera      p4pcal.Camera (p4pcal.load_camera or p4pcal.Camera.from_opencv)
  target      p4pcal.Target (p4pcal.target("checkerboard:9x6:25"))
  pixels      px, one per target point in target order: (n, 2), or cv2's (n, 1, 2) or (1, n, 2),
              any real dtype (pixel centres at integer coordinates, origin top-left, as OpenCV);
              a row of NaN is a point not seen
  estimator   "refined" (Ceres refinement from the closed form), "closed_form" or "paper"
              (the seed's eq. 7-11 as printed)
  pixel_sigma image noise, px; None: estimated from the residuals when 2n - 6 >= 10, else
              0.3 px assumed (the Pose's message says which)
  circles     True when the pixels are measured circle centres (p4pcal.detect on a circle grid):
              their perspective bias is removed, iterating with the pose
  intrinsics_covariance  add the camera's intrinsics covariance (a camera from p4pcal
              calibrate) to the pose covariance

Returns a Pose: attitude_deg (azimuth, pitch, roll), translation_mm, rvec (OpenCV Rodrigues, rad),
covariance (6 x 6, azimuth, pitch, roll [deg], tx, ty, tz [mm]), sigma (its 1-sigma), rms_px,
ambiguous (the mirror pose is not excluded). Raises p4pcal.Error when no pose can be estimated,
InvalidInputError (a ValueError) for pixels of the wrong shape, TypeError for non-numbers.)";

using PoseClass = py::class_<PoseResult>;

// What became of the image and the pose itself.
void AddPoseValues(PoseClass& cls) {
  cls.def_property_readonly("ok", &PoseResult::ok, "True when a pose was estimated (else status and message say why)")
      .def_property_readonly("image", [](const PoseResult& r) { return r.pose.image; },
                             "the image file's path as given (\"pixels\" for estimate_pose)")
      .def_property_readonly("status", [](const PoseResult& r) { return r.pose.StatusName(); },
                             "ok, the detection's status (not_found, unreadable, ...) or estimation_failed")
      .def_property_readonly("message", [](const PoseResult& r) { return r.pose.message; },
                             "what happened, one line: the noise used (px), the mirror test, or why there is no pose")
      .def_property_readonly("estimator", [](const PoseResult& r) { return EstimatorName(r.pose.estimate.estimator); },
                             "refined, closed_form or paper")
      .def_property_readonly("n_points", [](const PoseResult& r) { return r.ok() ? r.pose.points_px.size() : 0; },
                             "the target points the pose was estimated from")
      .def_property_readonly("attitude_deg", [](const PoseResult& r) { r.RequireOk(); return AttitudeDeg(r.pose.estimate.attitude); },
                             "(azimuth, pitch, roll), deg: R = R_Y(roll) R_X(pitch) R_Z(azimuth), seed eq. 4")
      .def_property_readonly("translation_mm", [](const PoseResult& r) -> Eigen::Vector3d {
        r.RequireOk();
        return r.pose.estimate.camera_from_target.translation_mm;
      }, "t of x_camera = R x_target + t, mm")
      .def_property_readonly("rotation", [](const PoseResult& r) -> Eigen::Matrix3d {
        r.RequireOk();
        return NearestRotation(r.pose.estimate.camera_from_target.rotation);
      }, "R (3 x 3, unitless)")
      .def_property_readonly("rvec", [](const PoseResult& r) -> Eigen::Vector3d {
        r.RequireOk();
        return RvecFromRotation(NearestRotation(r.pose.estimate.camera_from_target.rotation));
      }, "OpenCV's Rodrigues vector of R, rad (cv2.solvePnP's rvec)");
}

// The pose's uncertainty, fit and points; to_dict, __repr__.
void AddPoseUncertainty(PoseClass& cls) {
  cls.def_property_readonly("covariance", [](const PoseResult& r) {
        return CovarianceOrNone(r, Total(r.pose));
      }, "6 x 6 covariance of (azimuth, pitch, roll [deg], tx, ty, tz [mm]): image noise plus, when included, the "
         "intrinsics' share; None when it could not be computed (message says why)")
      .def_property_readonly("covariance_pixels", [](const PoseResult& r) {
        return CovarianceOrNone(r, PixelsShare(r.pose));
      }, "the image-noise share of covariance (deg, mm)")
      .def_property_readonly("covariance_intrinsics", [](const PoseResult& r) {
        return CovarianceOrNone(r, r.pose.intrinsics_covariance);
      }, "the intrinsics' share of covariance (deg, mm), or None")
      .def_property_readonly("sigma", [](const PoseResult& r) -> py::object {
        if (!r.ok() || !r.pose.covariance) return py::none();
        return py::cast(Vector6d(DegreesCovariance(r.pose.covariance->quantities).diagonal().cwiseSqrt()));
      }, "1-sigma of (azimuth, pitch, roll [deg], tx, ty, tz [mm]), or None")
      .def_property_readonly("pixel_sigma_px", [](const PoseResult& r) { return r.pose.covariance ? r.pose.covariance->sigma_px : 0.0; },
                             "the image noise the covariance is scaled by, px")
      .def_property_readonly("rms_px", [](const PoseResult& r) { return r.pose.rms_px; }, "RMS reprojection error, px")
      .def_property_readonly("ambiguous", [](const PoseResult& r) { return r.pose.estimate.refined && r.pose.estimate.refined->ambiguous; },
                             "the mirror pose (the other planar solution) is not excluded by the chi-square test")
      .def_property_readonly("near_gimbal_limit", [](const PoseResult& r) { return r.pose.near_gimbal_limit; },
                             "pitch within 1 deg of +-90 deg: azimuth and roll are not separately determined")
      .def_property_readonly("points_px", [](const PoseResult& r) { return PointsArray(r.pose.points_px); },
                             "the pixels used, n x 2, px (circle centres with their perspective bias removed)")
      .def_property_readonly("reprojected_px", [](const PoseResult& r) { return PointsArray(r.pose.reprojected); },
                             "the target points reprojected at the estimate, n x 2, px")
      .def("to_dict", [](const PoseResult& r) {
        const Table table = ImagePosesTable({r.pose});
        return RowDict(table.columns, table.rows.front());
      }, "The row of `p4pcal pose --csv` for this pose, keyed by its columns (deg, mm, px; None where empty).")
      .def("__repr__", &PoseRepr);
}

}  // namespace

void BindPose(py::module_& m) {
  BindOptions(m, "ImagePoseOptions", ImagePoseOptionFields(),
              "The options of a pose, one property per field (the CLI's flags of pose are the same names with '-' "
              "and without the unit: pixel_sigma_px is --pixel-sigma).");
  PoseClass cls(m, "Pose", "A pose camera_from_target with its uncertainty (angles deg, lengths mm).");
  AddPoseValues(cls);
  AddPoseUncertainty(cls);
  m.def("estimate_pose", &EstimatePoseBinding, py::arg("camera"), py::arg("target"), py::arg("pixels"),
        py::arg("estimator") = "refined", py::arg("pixel_sigma") = py::none(), py::arg("circles") = false,
        py::arg("intrinsics_covariance") = true, kEstimatePoseDoc);
  m.def("pose_images", &PoseImagesBinding, py::arg("camera"), py::arg("target"), py::arg("paths"),
        py::arg("threads") = 0, py::arg("estimator") = "refined", py::arg("pixel_sigma") = py::none(),
        py::arg("detector") = "auto", py::arg("intrinsics_covariance") = true, py::arg("as_columns") = false,
        "`p4pcal pose` on image files, directories (their images, sorted) or glob patterns (str or os.PathLike), "
        "on `threads` threads (0: every core). Returns one Pose per image in input order (a failed image has its "
        "status and message, the others go on); as_columns=True: a dict of numpy columns named as `p4pcal pose "
        "--csv` (angles deg, lengths mm, px; NaN where empty), which pandas.DataFrame takes. Ctrl-C stops it "
        "(KeyboardInterrupt) after the images being read.");
}

}  // namespace p4pcal::python
