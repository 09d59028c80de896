// SPDX-License-Identifier: Apache-2.0
// The ground truth of a rendered image (vision/render.h), written beside it as YAML.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>


namespace p4pcal {

struct Pose;

// The ground truth of a rendered image as YAML: pose, attitude (deg) and true points (px).
std::string RenderTruthYaml(const std::string& image, const Pose& camera_from_target,
                            const std::vector<Eigen::Vector2d>& truth_px);

}  // namespace p4pcal
