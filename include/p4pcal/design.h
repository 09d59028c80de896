// A system design: the camera, the target, the nominal poses and the error sources of a
// calibration rig, as read from the YAML file documented in docs/config.md.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "p4pcal/attitude.h"
#include "p4pcal/budget.h"
#include "p4pcal/camera.h"
#include "p4pcal/error.h"
#include "p4pcal/estimator.h"
#include "p4pcal/target.h"

namespace p4pcal {

// A target to compare against the design's own, with the name of the series it belongs to.
struct TargetVariant {
  std::string group;
  PlanarTarget target;
};

// The most target points one design may hold, its target and alternative targets together (ten
// of the largest supported targets): aliases let a few lines name thousands of large targets.
inline constexpr long long kMaxDesignTargetPoints = 10 * kMaxTargetPoints;

struct SystemDesign {
  Intrinsics camera;
  PlanarTarget target;
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  std::vector<Attitude> attitudes;
  ErrorSources errors;
  std::vector<Estimator> estimators;
  std::vector<TargetVariant> alternative_targets;  // optional; for `p4pcal compare-targets`
};

// Parses the YAML text of a design. `source` names it in error messages ("file.yaml").
// Errors are one line naming the key, e.g. "file.yaml: camera.focal_length_mm: missing".
StatusOr<SystemDesign> ParseSystemDesign(const std::string& yaml_text, const std::string& source);
StatusOr<SystemDesign> LoadSystemDesign(const std::string& path);

// The budget (budget.h) of each of the design's estimators at each nominal attitude, estimators
// outer. An error names the attitude ("nominal.attitudes_deg[2] (refined): ...").
StatusOr<std::vector<Budget>> ComputeDesignBudgets(const SystemDesign& design);

// The seed's Tables 1 and 2 (the text of data/zhu2018_table1.yaml, built in).
const std::string& SeedDesignYaml();
SystemDesign SeedDesign();

}  // namespace p4pcal
