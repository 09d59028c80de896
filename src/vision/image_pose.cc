// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/vision/image_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <sstream>
#include <utility>

#include <glob.h>

#include <yaml-cpp/yaml.h>

#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/pose.h"
#include "p4pcal/base/names.h"
#include "p4pcal/base/target.h"
#include "p4pcal/estimators/estimator_names.h"
#include "vision/detect_internal.h"
#include "base/parallel.h"

namespace p4pcal {
namespace {

bool IsImageFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".pbm", ".webp"}) {
    if (ext == e) return true;
  }
  return false;
}

ImagePose Failed(ImagePose pose, PoseStatus status, const std::string& message) {
  pose.status = status;
  pose.message = message;
  return pose;
}

}  // namespace

namespace {

Status ParseEstimatorField(const std::string& text, ImagePoseOptions* o) {
  StatusOr<Estimator> estimator = ParseEstimator(text);
  if (!estimator.ok()) return estimator.status().WithContext("estimator");
  o->estimator = *estimator;
  return Status::Ok();
}
std::string FormatEstimatorField(const ImagePoseOptions& o) { return EstimatorName(o.estimator); }

std::vector<OptionField<ImagePoseOptions>> MakeImagePoseOptionFields() {
  using O = ImagePoseOptions;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  return {
      TextField<O>("estimator", ParseEstimatorField, FormatEstimatorField, "refined, closed_form or paper")
          .WithChoices(EstimatorNames),
      NumberField<O>("pixel_sigma_px", &O::pixel_sigma_px, kMinPixelSigmaPx, kMaxPixelSigmaPx,
                     "estimated per view", "a pixel sigma in [1e-6, 1000] px, or 0 (estimated)",
                     "image noise for the covariance, px, or auto (estimated per view)")
          .WithZeroWord("auto")
          .WithPlaceholder("PX|auto")
          .WithCheck([](double sigma_px, const char* name) { return CheckPixelSigma(sigma_px, name); }),
      IntField<O>("min_dof_for_sigma", &O::min_dof_for_sigma, 1, 1000000, "1 to 10^6 degrees of freedom",
                  "auto estimates a view's sigma when it has at least this many degrees of freedom (2n - 6)"),
      NumberField<O>("fallback_sigma_px", &O::fallback_sigma_px, kMinPixelSigmaPx, kMaxPixelSigmaPx, "",
                     "a pixel sigma in [1e-6, 1000] px",
                     "px assumed by auto when a view has fewer degrees of freedom")
          .WithCheck([](double sigma_px, const char* name) { return CheckPixelSigma(sigma_px, name, false); }),
      NumberField<O>("max_rms_px", &O::max_rms_px, 0, kInf, "", "a finite RMS >= 0 px (0: no limit)",
                     "a pose whose reprojection RMS exceeds this is not a result (estimation_failed), px; 0: no limit"),
  };
}

}  // namespace

const std::vector<OptionField<ImagePoseOptions>>& ImagePoseOptionFields() {
  static const std::vector<OptionField<ImagePoseOptions>> fields = MakeImagePoseOptionFields();
  return fields;
}

Status ImagePoseOptions::Validate() const {
  if (Status s = CheckFields(ImagePoseOptionFields(), *this); !s.ok()) return s;
  if (Status s = run.Validate(); !s.ok()) return s;
  if (Status s = detect.Validate(); !s.ok()) return s;
  return refine.Validate();
}

const char* ImagePose::StatusName() const {
  switch (status) {
    case PoseStatus::kOk: return "ok";
    case PoseStatus::kDetectionFailed: return DetectionStatusName(detection.status);
    case PoseStatus::kEstimationFailed: return "estimation_failed";
  }
  return "unknown";
}

StatusOr<std::vector<std::string>> ExpandImagePaths(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<std::string> images;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      std::vector<std::string> found;
      for (const auto& entry : fs::directory_iterator(path, ec)) {
        if (entry.is_regular_file() && IsImageFile(entry.path())) found.push_back(entry.path().string());
      }
      if (found.empty()) return Status::Error(path + ": directory has no images");
      std::sort(found.begin(), found.end());
      images.insert(images.end(), found.begin(), found.end());
    } else if (fs::exists(path, ec)) {  // a failure other than "no such file" stays in ec (a link loop)
      images.push_back(path);
    } else if (path.find_first_of("*?[") != std::string::npos) {
      glob_t matches{};
      const int rc = glob(path.c_str(), 0, nullptr, &matches);
      std::vector<std::string> found;
      for (size_t i = 0; rc == 0 && i < matches.gl_pathc; ++i) found.push_back(matches.gl_pathv[i]);
      globfree(&matches);
      if (found.empty()) return Status::FileNotFound(path + ": pattern matches no file");
      std::sort(found.begin(), found.end());
      images.insert(images.end(), found.begin(), found.end());
    } else {
      return Status::FileNotFound(path + ": " + (ec ? ec.message() : std::string("no such file or directory")));
    }
  }
  return images;
}

namespace {

// Circle centres: the perspective bias removed, iterating with the pose (detect.h); the
// refinement in the loop skips the mirror, which the final estimate tests once.
void RemoveCircleBias(const Intrinsics& camera, const PlanarTarget& target, const ImagePoseOptions& options,
                      ImagePose* pose) {
  EstimatorOptions loop;
  loop.refine = options.refine;
  loop.refine.refine_mirror = false;
  for (int iteration = 0; iteration < 5; ++iteration) {
    StatusOr<PoseEstimate> start = EstimatePose(camera, target, pose->points_px, loop);
    if (!start.ok()) break;
    StatusOr<std::vector<Eigen::Vector2d>> bias =
        CircleCentreBias(camera, target, start->camera_from_target, options.detect.circle_centre);
    if (!bias.ok()) break;
    double change = 0;
    pose->circle_bias_px = 0;
    for (size_t i = 0; i < bias->size(); ++i) {
      const Eigen::Vector2d corrected = pose->detection.pixels[i] + (*bias)[i];
      change = std::max(change, (corrected - pose->points_px[i]).norm());
      pose->circle_bias_px = std::max(pose->circle_bias_px, (*bias)[i].norm());
      pose->points_px[i] = corrected;
    }
    if (change < 1e-5) break;
  }
}

// The one sigma of a view: the given one, or estimated from the residuals when there are enough
// degrees of freedom (0 here), else the fallback, with a note saying so.
double ViewSigma(const PlanarTarget& target, const ImagePoseOptions& options, std::string* note) {
  const int dof = 2 * target.size() - 6;
  if (options.pixel_sigma_px > 0 || dof >= options.min_dof_for_sigma) return options.pixel_sigma_px;
  *note = "; pixel sigma " + FormatNumber(options.fallback_sigma_px) + " px assumed (" + std::to_string(dof) +
          " degrees of freedom are too few to estimate it)";
  return options.fallback_sigma_px;
}

}  // namespace

namespace {

// Detection never throws (detect.h); the estimation's only exception is an allocation that
// cannot be met, which is this image's failure, not the batch's end.
ImagePose PoseFromFile(const std::string& image_path, const Intrinsics& camera, const PlanarTarget& target,
                       const ImagePoseOptions& options, internal::DecodeBuffers* buffers) {
  Detection detection = internal::DetectTargetInFile(image_path, target, options.detect, camera.width_px,
                                                     camera.height_px, buffers);
  try {
    return PoseFromDetection(camera, target, std::move(detection), options, image_path);
  } catch (const std::exception& e) {
    ImagePose pose;
    pose.image = image_path;
    const bool memory = dynamic_cast<const std::bad_alloc*>(&e) != nullptr;
    return Failed(pose, PoseStatus::kEstimationFailed,
                  memory ? "out of memory while estimating the pose" : std::string("internal error: ") + e.what());
  }
}

}  // namespace

ImagePose EstimateImagePose(const std::string& image_path, const Intrinsics& camera,
                            const PlanarTarget& target, const ImagePoseOptions& options) {
  internal::DecodeBuffers buffers;
  return PoseFromFile(image_path, camera, target, options, &buffers);
}

namespace {

// The reprojection of the target at `at` and its RMS against the points.
void Reproject(const Intrinsics& camera, const PlanarTarget& target, const Pose& at, ImagePose* pose) {
  StatusOr<std::vector<Eigen::Vector2d>> reprojected = ProjectTarget(camera, at, target);
  if (!reprojected.ok()) return;
  pose->reprojected = *reprojected;
  double ssr = 0;
  for (size_t i = 0; i < pose->points_px.size(); ++i) ssr += (pose->reprojected[i] - pose->points_px[i]).squaredNorm();
  pose->rms_px = std::sqrt(ssr / pose->points_px.size());
}

// The image noise's covariance, and the intrinsics' share when the options carry one; what was
// done, appended to *note.
void AddCovariance(const Intrinsics& camera, const PlanarTarget& target, const ImagePoseOptions& options,
                   const PoseCovariance& covariance, ImagePose* pose, std::string* note) {
  pose->covariance = covariance;
  if (options.intrinsics_covariance) {
    StatusOr<Matrix6d> added = PropagateIntrinsicsCovariance(camera, target, pose->estimate.refined->camera_from_target,
                                                             *options.intrinsics_covariance);
    if (added.ok()) {
      pose->intrinsics_covariance = *added;
      pose->covariance->quantities += *added;
    } else {
      *note += "; intrinsics covariance not propagated: " + added.status().message();
    }
  }
  if (pose->covariance->sigma_estimated) {
    *note = "; pixel sigma " + FormatNumber(pose->covariance->sigma_px, 4) + " px estimated" + *note;
  }
  if (pose->intrinsics_covariance) *note += "; intrinsics covariance included";
}

}  // namespace

namespace {
// The pose of `pose`'s points (one per point of `target`, in its order).
ImagePose PoseFromPoints(const Intrinsics& camera, const PlanarTarget& target, const ImagePoseOptions& options,
                         ImagePose pose);
}  // namespace

ImagePose PoseFromDetection(const Intrinsics& camera, const PlanarTarget& target, Detection detection,
                            const ImagePoseOptions& options, const std::string& image) {
  ImagePose pose;
  pose.image = image;
  pose.detection = std::move(detection);
  if (pose.detection.status != DetectionStatus::kOk) {
    return Failed(pose, PoseStatus::kDetectionFailed, pose.detection.message);
  }
  pose.points_px = pose.detection.pixels;
  // A partial view (coded targets): the pose from the points seen, as a target of their own.
  StatusOr<PlanarTarget> seen = pose.detection.whole(target.size()) ? StatusOr<PlanarTarget>(target)
                                                                    : SubTarget(target, pose.detection.ids);
  if (!seen.ok()) return Failed(pose, PoseStatus::kEstimationFailed, seen.status().message());
  if (seen->size() < target.size()) {
    const std::string count = std::to_string(seen->size()) + " of the target's " + std::to_string(target.size()) + " points seen";
    if (seen->size() < 4) return Failed(pose, PoseStatus::kEstimationFailed, count + ": a pose needs at least 4, not on one line");
    if (Status s = CheckTargetGeometry(*seen); !s.ok()) {
      return Failed(pose, PoseStatus::kEstimationFailed, count + ", and " + s.message() + ": a pose needs 4 not on one line");
    }
  }
  return PoseFromPoints(camera, *seen, options, std::move(pose));
}

namespace {

ImagePose PoseFromPoints(const Intrinsics& camera, const PlanarTarget& target, const ImagePoseOptions& options,
                         ImagePose pose) {
  if (pose.detection.circles) RemoveCircleBias(camera, target, options, &pose);
  const std::vector<Eigen::Vector2d>& pixels = pose.points_px;
  // The chosen estimator with its covariance; the refinement runs for every estimator (the
  // residuals for the pixel sigma, the mirror test). One sigma for the mirror's chi-square and
  // the covariance.
  std::string note;
  EstimatorOptions estimator;
  estimator.estimator = options.estimator;
  estimator.refine = options.refine;
  estimator.refine.pixel_sigma_px = ViewSigma(target, options, &note);
  estimator.covariance = true;
  StatusOr<PoseEstimate> estimate = EstimatePose(camera, target, pixels, estimator);
  if (!estimate.ok()) return Failed(pose, PoseStatus::kEstimationFailed, estimate.status().message());
  pose.estimate = std::move(*estimate);
  const RefinedPose& refinement = *pose.estimate.refined;  // covariance = true: always run
  // Reprojection at the estimate (for `paper` its rotation is not orthonormal: use the nearest).
  const Pose at{NearestRotation(pose.estimate.camera_from_target.rotation), pose.estimate.camera_from_target.translation_mm};
  Reproject(camera, target, at, &pose);
  if (options.max_rms_px > 0) {
    ImagePose refined;
    refined.points_px = pose.points_px;
    refined.rms_px = std::numeric_limits<double>::infinity();  // stays so where the points do not project
    Reproject(camera, target, refinement.camera_from_target, &refined);
    if (!(refined.rms_px <= options.max_rms_px)) {
      return Failed(pose, PoseStatus::kEstimationFailed,
                    "the points miss the target's best pose by " + FormatNumber(refined.rms_px, 4) +
                        " px RMS, more than any detector's error (limit " + FormatNumber(options.max_rms_px) +
                        " px): the camera file or the target does not describe this image");
    }
  }
  if (pose.estimate.covariance) {
    AddCovariance(camera, target, options, *pose.estimate.covariance, &pose, &note);
  } else {
    note = "; no covariance: " + pose.estimate.covariance_error;
  }
  if (pose.detection.circles) {
    note += "; perspective bias of circle centres removed (largest " + FormatNumber(pose.circle_bias_px, 3) + " px)";
  }
  pose.status = PoseStatus::kOk;
  pose.message = pose.detection.message.empty() && note.rfind("; ", 0) == 0 ? note.substr(2)
                                                                           : pose.detection.message + note;
  if (refinement.ambiguous) pose.message += "; mirror pose not excluded (chi2 difference " +
                                            FormatNumber(refinement.chi2_difference, 3) + ")";
  AttitudeFromRotation(at.rotation, &pose.near_gimbal_limit, kGimbalReportCosine);
  if (pose.near_gimbal_limit) {
    pose.message += "; pitch within 1 deg of +-90: azimuth and roll are not separately determined (gimbal limit)";
  }
  return pose;
}

}  // namespace

std::vector<ImagePose> EstimateImagePoses(const std::vector<std::string>& image_paths,
                                          const Intrinsics& camera, const PlanarTarget& target,
                                          const ImagePoseOptions& options) {
  std::vector<ImagePose> poses(image_paths.size());
  // Each thread calls its own copy of the body (parallel.h), and so keeps its own buffers; images
  // are taken one at a time, their costs differ by orders of magnitude.
  internal::ParallelFor(
      static_cast<int>(image_paths.size()), options.run,
      [&, buffers = internal::DecodeBuffers{}](int i) mutable {
        poses[i] = PoseFromFile(image_paths[i], camera, target, options, &buffers);
      },
      /*max_block=*/1);
  return poses;
}


}  // namespace p4pcal
