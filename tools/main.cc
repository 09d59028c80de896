// SPDX-License-Identifier: Apache-2.0
// p4pcal: camera attitude calibration from planar targets, with honest uncertainty.
// A table of subcommands, one cmd_<name>.cc each; the library does all the work.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <glog/logging.h>
#include <opencv2/core/utils/logger.hpp>

#include "commands.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/version.h"
#include "p4pcal/vision/detect.h"

namespace {

struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>& args);
  const char* summary;
};

const Command kCommands[] = {
    {"budget", &p4pcal::cli::RunBudget,
     "first-order attitude error budget of a rig design (the seed's Table 3, extended)"},
    {"simulate", &p4pcal::cli::RunSimulate,
     "Monte Carlo of a rig design beside the budget's prediction, per source"},
    {"calibrate", &p4pcal::cli::RunCalibrate,
     "intrinsics and their covariance from images (or corners) of a planar target"},
    {"detect", &p4pcal::cli::RunDetect,
     "a target's points with their ids in each image, as a corners file (mrcal's format)"},
    {"pose", &p4pcal::cli::RunPose,
     "attitude, translation and their uncertainty for each image of a planar target"},
    {"render", &p4pcal::cli::RunRender,
     "images of a target at a design's nominal poses, with ground truth"},
    {"next-view", &p4pcal::cli::RunNextView,
     "which view to take next: candidate poses (or frames) ranked by the calibration they would give"},
    {"triangulate", &p4pcal::cli::RunTriangulate,
     "3D points, lengths and depth precision from a calibrated rig, with the calibration's and the pixels' parts"},
    {"design", &p4pcal::cli::RunDesign,
     "the cheapest rig design (target size, points, distance) that meets a required precision"},
    {"compare-targets", &p4pcal::cli::RunCompareTargets,
     "attitude precision of alternative targets (e.g. 4 points against grids), plotted"},
    {"diff", &p4pcal::cli::RunDiff,
     "are two calibrations of one camera the same? their projection difference, in px and sigma"},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: p4pcal <command> [flags]   (p4pcal <command> --help for its flags)\n"
               "       p4pcal --version\n\n"
               "Camera attitude and intrinsic calibration from planar targets, with the uncertainty of\n"
               "every result (Zhu et al. 2018's closed-form P4P and error budget, refined over n points).\n\n"
               "commands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-16s %s\n", c.name, c.summary);
  std::fprintf(out,
               "\nexit status: 0 success, 1 bad input or no result, 2 bad flags or arguments, 3 a result\n"
               "that does not meet the precision asked for (calibrate, pose, diff, design), 4 views that do not\n"
               "determine the calibration (calibrate); each command's --help says which it uses\n\n"
               "p4pcal %s\n", p4pcal::Version());
}

// The inputs a command was given (the flags that name input files), for the last-resort message:
// "--images DIR, --camera FILE".
std::string InputsOf(const std::vector<std::string>& args) {
  std::string inputs;
  for (size_t i = 0; i < args.size(); ++i) {
    for (const char* flag : {"--images", "--corners", "--camera", "--config", "--target"}) {
      const std::string f = flag;
      std::string value;
      if (args[i] == f && i + 1 < args.size()) value = args[i + 1];
      if (args[i].rfind(f + "=", 0) == 0) value = args[i].substr(f.size() + 1);
      if (!value.empty()) inputs += (inputs.empty() ? "" : ", ") + f + " " + value;
    }
  }
  return inputs;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenCV's own ceiling on decoded image size, for formats whose header p4pcal does not read
  // first (detect.h): the same 2^28 px. A value the user set in the environment is kept.
  p4pcal::LimitOpenCvImageSize();
  // p4pcal says what went wrong in its own one line; OpenCV's log lines would precede it.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  // Ceres' warnings too: a splined lens's near gauge freedom (a uniform correction against the
  // poses) makes a trial step's Cholesky fail now and then, which Levenberg-Marquardt answers with
  // more damping, as it should; its glog line would read as a failure.
  FLAGS_minloglevel = google::GLOG_ERROR;
  if (argc < 2) {
    PrintUsage(stderr);
    return p4pcal::cli::kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return p4pcal::cli::kExitOk;
  }
  if (name == "--commands") {  // for shell completion and the man pages' build: "name<TAB>summary" lines
    for (const Command& c : kCommands) std::printf("%s\t%s\n", c.name, c.summary);
    return p4pcal::cli::kExitOk;
  }
  if (name == "--version" || name == "-V") {
    std::printf("p4pcal %s\n", p4pcal::Version());
    return p4pcal::cli::kExitOk;
  }
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    using p4pcal::InstallTerminationHandlers;
    // A signal that would end the process says so in one line and waits for a write in progress
    // (io.h): every output is whole or as it was.
    InstallTerminationHandlers(("p4pcal " + name).c_str());
    // The library returns errors as values; anything thrown all the same (an allocation that
    // cannot be met, a third-party library's exception) ends the command with one line, not an abort.
    // The library catches what it can where it can name the input (an image of a batch); this
    // names the command's inputs.
    const std::vector<std::string> args(argv + 2, argv + argc);
    const std::string inputs = InputsOf(args);
    const std::string on = inputs.empty() ? "" : " (working on " + inputs + ")";
    try {
      return c.run(args);
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "p4pcal %s: out of memory%s\n", c.name, on.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "p4pcal %s: internal error: %s%s\n", c.name, e.what(), on.c_str());
    }
    return p4pcal::cli::kExitFailure;
  }
  std::vector<std::string> names;
  for (const Command& c : kCommands) names.push_back(c.name);
  const std::string nearest = p4pcal::cli::NearestName(name, names);
  std::fprintf(stderr, "p4pcal: unknown command '%s'%s\n", p4pcal::cli::Printable(name).c_str(),
               nearest.empty() ? "" : ("; did you mean " + nearest + "?").c_str());
  PrintUsage(stderr);
  return p4pcal::cli::kExitUsage;
}
