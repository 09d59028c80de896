// SPDX-License-Identifier: Apache-2.0
// The verdict on a rig (calibration/rig.h): each camera's own verdict (verdict.h, on its own
// calibration: a model that misses one camera's data misses it in the rig too), and the rig's own
// checks, with the same severities and meanings:
//   shared_frames    a pair of cameras that shares one frame: their relative pose rests on one view
//                    of the board (a warning naming the pair and the frame);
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
  std::string check;  // shared_frames, conditional, point_precision
  Severity severity = Severity::kOk;
  std::string summary, action;
};

struct RigVerdict {
  std::vector<Verdict> cameras;  // each camera's own, in the rig's order
  std::vector<RigFinding> findings;
  std::string headline;  // the overall judgement first, then the main finding

  Severity severity() const;    // the worst of the cameras' and the findings'
  Usability usability() const;  // the worst of the cameras' (the rig's findings warn only)
};

// `cameras` and `options` as CalibrateRig took them (each camera's views and its own options).
StatusOr<RigVerdict> JudgeRig(const PlanarTarget& target, const std::vector<RigCamera>& cameras,
                              const RigCalibration& rig, const VerdictOptions& options = {});

}  // namespace p4pcal
