// SPDX-License-Identifier: Apache-2.0
// The verdict on a rig (calibration/rig.h): each camera's own verdict (verdict.h, on its own
// calibration: a model that misses one camera's data misses it in the rig too), and the rig's own
// checks, with the same severities and meanings:
//   shared_frames    a pair of cameras that shares one frame: their relative pose rests on one view
//                    of the board (a warning naming the pair and the frame);
//   pose_determination  per camera, the least determined parameter of its pose from the reference:
//                    a translation's sigma against the baseline, a rotation's against 1 rad (%),
//                    judged by max_relative_sigma_percent (a failure, not usable) and
//                    warn_relative_sigma_percent (a warning) as one camera's focal length is, and
//                    named with the parameter it trades against (its largest correlation);
//   frames_per_pair  how many frames each pair of cameras shares (pairs with none are joined
//                    through the others);
//   conditional      the intrinsics were held exactly: the poses' sigmas ignore their uncertainty
//                    (a warning);
//   point_precision  a point on the reference camera's axis at the working range (each camera's
//                    options' working_range_mm, else the frames' median distance): its sigma_z split
//                    into the calibration's part and the observations' (at the rig's pixel sigma),
//                    and after how many averaged observations the calibration's part dominates;
//                    rays so near parallel that the first order no longer holds: a warning.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/error.h"
#include "p4pcal/calibration/rig.h"

namespace p4pcal {

struct RigFinding {
  std::string check;  // shared_frames, pose_determination, frames_per_pair, conditional, point_precision
  Severity severity = Severity::kOk;
  std::string summary, action;
  Usability failure_means = Usability::kNotUsableYet;  // what a failure makes of the rig
};

struct RigVerdict {
  std::vector<Verdict> cameras;  // each camera's own, in the rig's order
  std::vector<RigFinding> findings;
  std::string headline;  // the overall judgement first, then the main finding

  Severity severity() const;    // the worst of the cameras' and the findings'
  Usability usability() const;  // the worst of the cameras' and of the failed findings' meanings
};

// `cameras` and `options` as CalibrateRig took them (each camera's views and its own options).
StatusOr<RigVerdict> JudgeRig(const PlanarTarget& target, const std::vector<RigCamera>& cameras,
                              const RigCalibration& rig, const VerdictOptions& options = {});

}  // namespace p4pcal
