// SPDX-License-Identifier: Apache-2.0
// The subcommands' entry points; each returns a process exit code (cli.h).
#pragma once

#include <string>
#include <vector>

#include "cli.h"

namespace p4pcal::cli {

int RunBudget(const std::vector<std::string>& args);
int RunCalibrate(const std::vector<std::string>& args);
int RunSimulate(const std::vector<std::string>& args);
int RunCompareTargets(const std::vector<std::string>& args);
int RunDiff(const std::vector<std::string>& args);
int RunPose(const std::vector<std::string>& args);
int RunRender(const std::vector<std::string>& args);
int RunDetect(const std::vector<std::string>& args);
int RunDesign(const std::vector<std::string>& args);
int RunNextView(const std::vector<std::string>& args);
int RunTriangulate(const std::vector<std::string>& args);

}  // namespace p4pcal::cli
