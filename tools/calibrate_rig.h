// SPDX-License-Identifier: Apache-2.0
// `calibrate` with two or more --camera NAME=GLOB: a rig (calibration/rig.h), its views from each
// camera's images (or a corners file's), its files and its summary.
#pragma once

#include <string>
#include <vector>

#include "calibration_input.h"
#include "cli.h"
#include "p4pcal/analysis/verdict.h"

namespace p4pcal::cli {

struct RigFlags {
  std::vector<std::string> cameras;  // NAME=GLOB, the reference first
  std::string opencv_stereo;         // cv::stereoCalibrate's file (two cameras)
  std::vector<std::string> priors;   // NAME=CAMERA_FILE
  bool hold_intrinsics = false;
};

void AddRigFlags(FlagParser* flags, RigFlags* f);

// calibrate's files a rig writes: --output (the rig file), --kalibr and --basalt (every camera),
// --report (a directory: the rig's figures and each camera's report in NAME/).
struct RigOutputs {
  std::string rig, kalibr, basalt, report;
};

// The rig from the flags: --target, the input's options for every camera, its files;
// the verdict (rig_verdict.h); the exit status as one camera's: 4 the frames do not determine the rig
// (no file written), 3 a camera misses --max-uncertainty, 5 a camera is not usable yet (files written).
int CalibrateRigCommand(const std::string& command, const RigFlags& rig, const CalibrationInputFlags& input,
                        const CalibrateOptions& options, const DetectOptions& detect, const VerdictOptions& verdict,
                        const RigOutputs& outputs, bool quiet);

}  // namespace p4pcal::cli
