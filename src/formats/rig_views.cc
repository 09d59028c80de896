// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/rig_views.h"

#include <fnmatch.h>

#include <string>
#include <utility>
#include <vector>

#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal {
namespace {

// The views whose name the camera's glob matches, with their frames; an error when none does.
Status KeepFramed(const RigCameraGlob& glob, std::vector<CalibrationView> views, RigCamera* camera) {
  for (CalibrationView& v : views) {
    const std::string frame = FrameOfPath(glob, v.name);
    if (frame.empty()) continue;
    camera->frames.push_back(frame);
    camera->views.push_back(std::move(v));
  }
  if (camera->views.empty()) return Status::Error("camera " + glob.name + ": '" + glob.glob + "' matches no view");
  return Status::Ok();
}

}  // namespace

StatusOr<RigCameraGlob> ParseRigCameraGlob(const std::string& spec) {
  const size_t eq = spec.find('=');
  RigCameraGlob c;
  if (eq != std::string::npos) c = {spec.substr(0, eq), spec.substr(eq + 1)};
  const size_t star = c.glob.find('*');
  if (c.name.empty() || star == std::string::npos || c.glob.find('*', star + 1) != std::string::npos ||
      c.glob.find_first_of("?[") != std::string::npos) {
    return Status::Error("expected NAME=GLOB with one * (the frame: left07.jpg and right07.jpg are frame 07), got '" +
                         spec + "'");
  }
  if (Status s = CheckRigCameraName(c.name); !s.ok()) return s;
  return c;
}

std::string FrameOfPath(const RigCameraGlob& camera, const std::string& path) {
  const size_t star = camera.glob.find('*');
  if (star == std::string::npos) return "";
  const std::string prefix = camera.glob.substr(0, star), suffix = camera.glob.substr(star + 1);
  if (path.size() < prefix.size() + suffix.size() + 1 || path.compare(0, prefix.size(), prefix) != 0 ||
      path.compare(path.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return "";
  }
  return path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
}

StatusOr<std::vector<RigCamera>> RigCamerasFromImages(const std::vector<RigCameraGlob>& cameras, const PlanarTarget& target,
                                                      const DetectOptions& detect, const CalibrateOptions& options,
                                                      const RunControl& run) {
  std::vector<std::vector<std::string>> files;
  long long total = 0;
  for (const RigCameraGlob& g : cameras) {
    StatusOr<std::vector<std::string>> expanded = ExpandImagePaths({g.glob});
    if (!expanded.ok()) return expanded.status().WithContext("camera " + g.name);
    total += static_cast<long long>(expanded->size());
    files.push_back(std::move(*expanded));
  }
  std::vector<RigCamera> out;
  long long done = 0;
  for (size_t c = 0; c < cameras.size(); ++c) {
    RunControl camera_run = run;
    camera_run.progress = [&](long long d, long long) { run.Report(done + d, total); };
    StatusOr<CalibrationInput> detected = CalibrationViewsFromImages(files[c], target, detect, camera_run);
    if (!detected.ok()) return detected.status().WithContext("camera " + cameras[c].name);
    done += static_cast<long long>(files[c].size());
    out.push_back({cameras[c].name, detected->width_px, detected->height_px, {}, {}, options});
    if (Status s = KeepFramed(cameras[c], std::move(detected->views), &out.back()); !s.ok()) return s;
  }
  return out;
}

StatusOr<std::vector<RigCamera>> RigCamerasFromCornersFile(const std::vector<RigCameraGlob>& cameras, const std::string& path,
                                                           const PlanarTarget& target,
                                                           const std::vector<std::pair<int, int>>& sizes_px,
                                                           const CalibrateOptions& options) {
  if (sizes_px.size() != cameras.size()) return Status::Error(path + ": an image size for each camera is needed");
  StatusOr<std::vector<CalibrationView>> read = CalibrationViewsFromCornersFile(path, target);
  if (!read.ok()) return read.status();
  std::vector<RigCamera> out;
  for (size_t c = 0; c < cameras.size(); ++c) {
    out.push_back({cameras[c].name, sizes_px[c].first, sizes_px[c].second, {}, {}, options});
    std::vector<CalibrationView> matched;
    for (const CalibrationView& v : *read) {
      if (fnmatch(cameras[c].glob.c_str(), v.name.c_str(), 0) == 0) matched.push_back(v);
    }
    if (Status s = KeepFramed(cameras[c], std::move(matched), &out.back()); !s.ok()) return s;
  }
  return out;
}

Status SetRigCameraPrior(const CameraFile& file, bool model_named, RigCamera* camera) {
  if (!file.calibration) return Status::Error("carries no intrinsics_covariance (p4pcal calibrate's camera file does)");
  StatusOr<CameraModel> model = ParseCameraModel(file.calibration->model);
  if (!model.ok()) return model.status();
  if (model_named && *model != camera->options.model) {
    return Status::Error("is " + std::string(CameraModelName(*model)) + ", not the camera's model " +
                         CameraModelName(camera->options.model) + " (give the file's model, or none for the camera)");
  }
  camera->options.model = *model;
  camera->prior = file.camera;
  camera->prior_covariance = file.calibration->FullCovariance();
  return Status::Ok();
}

}  // namespace p4pcal
