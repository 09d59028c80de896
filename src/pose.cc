#include "p4pcal/pose.h"

#include <string>

#include "p4pcal/io.h"

namespace p4pcal {

StatusOr<std::vector<Eigen::Vector2d>> NormalizedTargetImage(const Pose& camera_from_target,
                                                            const PlanarTarget& target) {
  std::vector<Eigen::Vector2d> normalized;
  normalized.reserve(target.points_mm.size());
  for (int i = 0; i < target.size(); ++i) {
    const Eigen::Vector2d& p = target.points_mm[i];
    const Eigen::Vector3d x_camera = camera_from_target.Apply({p(0), p(1), 0.0});
    if (!(x_camera(2) > 0.0)) {
      return Status::Error("target point " + std::to_string(i + 1) +
                           " is not in front of the camera (Z_c = " + FormatNumber(x_camera(2), 6) +
                           " mm)");
    }
    normalized.push_back(x_camera.head<2>() / x_camera(2));
  }
  return normalized;
}

StatusOr<std::vector<Eigen::Vector2d>> ProjectTarget(const Intrinsics& camera,
                                                     const Pose& camera_from_target,
                                                     const PlanarTarget& target) {
  StatusOr<std::vector<Eigen::Vector2d>> normalized =
      NormalizedTargetImage(camera_from_target, target);
  if (!normalized.ok()) return normalized.status();
  std::vector<Eigen::Vector2d> pixels;
  pixels.reserve(normalized->size());
  for (const Eigen::Vector2d& k : *normalized) pixels.push_back(PixelFromNormalized(camera, k));
  return pixels;
}

StatusOr<std::vector<Eigen::Vector2d>> NormalizedFromPixels(
    const Intrinsics& camera, const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<Eigen::Vector2d> normalized;
  normalized.reserve(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    StatusOr<Eigen::Vector2d> k = NormalizedFromPixel(camera, pixels[i]);
    if (!k.ok()) return k.status().WithContext("image point " + std::to_string(i + 1));
    normalized.push_back(*k);
  }
  return normalized;
}

}  // namespace p4pcal
