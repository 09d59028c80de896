// SPDX-License-Identifier: Apache-2.0
// p4pcal next-view: which view to take next, from the views so far (calibration/next_view.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration_input.h"
#include "commands.h"
#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/next_view.h"
#include "p4pcal/estimators/pose_requirement.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/next_view_report.h"
#include "p4pcal/formats/target_spec.h"

namespace p4pcal::cli {
namespace {

constexpr const char* kCommand = "next-view";

struct NextViewFlags {
  CalibrationInputFlags input;
  std::string objective = "worst", required_sigma, working_pose, pose_target, candidates, csv, output, picture;
  double max_uncertainty_px = 0;
  int count = 0;
  bool quiet = false;
  FeasiblePoses feasible;  // the table's flags (FeasiblePosesFields) bind to it
  OptionFlags<FeasiblePoses> feasible_text;
};

void AddFlags(FlagParser* flags, NextViewFlags* f) {
  AddCalibrationInputFlags(flags, &f->input);
  flags->AddString("objective", &f->objective,
                   "worst or mean (projection uncertainty at the working range, px), pose (with --required-sigma), "
                   "or parameters with optional required sigmas: fx,cx or fx=0.5,k1=0.002 (their units)",
                   "worst|mean|pose|PARAM[=SIGMA],...");
  flags->AddDouble("max-uncertainty", &f->max_uncertainty_px,
                   "required projection uncertainty at the working range, px, as calibrate's: met, exit 0; not yet, exit 3 (0: none)");
  flags->AddString("required-sigma", &f->required_sigma,
                   "AZ,PITCH,ROLL[,TX,TY,TZ] (deg, mm): a pose requirement at the working pose (the pose objective)");
  flags->AddString("working-pose", &f->working_pose,
                   "AZ,PITCH,ROLL,TX,TY,TZ (deg, mm): camera_from_target of the pose objective (default: facing the camera on its axis at the working range)");
  flags->AddString("pose-target", &f->pose_target, "target spec of the pose objective (default: --target)");
  flags->AddString("candidates", &f->candidates,
                   "score and rank the views of this corners file (views not yet used) instead of sampled poses");
  flags->AddInt("count", &f->count, "candidates to list, best first (0: 5 sampled, or every listed candidate)");
  // The sampled poses' bounds from their table: flag, help and default together.
  AddOptionFlags(flags, FeasiblePosesFields(), &f->feasible, &f->feasible_text);
  flags->AddString("csv", &f->csv, "write the ranking here: rank,image,expected_objective,unit,... (deg, mm, px)");
  flags->AddString("output", &f->output, "write the ranking as YAML here (poses, outlines), for a capture script");
  flags->AddString("picture", &f->picture, "write an SVG of where the target should appear in the image (over the last image used, embedded in the SVG, when --images)");
  flags->AddBool("quiet", &f->quiet, "nothing on stdout");
}

// "A,B,C,D,E,F" in deg and mm: a camera_from_target pose.
StatusOr<Pose> ParseWorkingPose(const std::string& text) {
  const std::vector<std::string> items = SplitList(text);
  double v[6];
  for (size_t i = 0; i < items.size() && i < 6; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(items[i].c_str(), &end);
    if (*end != '\0' || !std::isfinite(v[i])) return Status::Error("--working-pose: '" + items[i] + "' is not a number");
  }
  if (items.size() != 6) return Status::Error("--working-pose: expected AZ,PITCH,ROLL,TX,TY,TZ (deg, mm)");
  if (!(v[5] > 0)) return Status::Error("--working-pose: TZ must be > 0 mm (the target in front of the camera)");
  return Pose::FromAttitude(Attitude::FromDegrees(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]));
}

Status ParseOptions(const NextViewFlags& f, CalibrateOptions* calibrate, DetectOptions* detect, NextViewOptions* next,
                    FeasiblePoses* feasible) {
  if (Status s = ParseCalibrationInputOptions(f.input, calibrate, detect); !s.ok()) return s;
  const std::string objective = !f.required_sigma.empty() && f.objective == "worst" ? "pose" : f.objective;
  if (Status s = ParseNextViewObjective(objective, calibrate->model, next); !s.ok()) return s.WithContext("--objective");
  if (!f.required_sigma.empty()) {
    StatusOr<PoseRequirement> requirement = PoseRequirement::Parse(f.required_sigma);
    if (!requirement.ok()) return requirement.status().WithContext("--required-sigma");
    next->pose_requirement = *requirement;
  }
  if (!f.working_pose.empty()) {
    StatusOr<Pose> pose = ParseWorkingPose(f.working_pose);
    if (!pose.ok()) return pose.status();
    next->working_pose = *pose;
  }
  if (!f.pose_target.empty()) {
    StatusOr<PlanarTarget> target = ParseTargetSpec(f.pose_target);
    if (!target.ok()) return target.status().WithContext("--pose-target");
    next->pose_target = *target;
  }
  next->required_px = f.max_uncertainty_px;
  if (Status s = FlagError(next->Validate(),
                           {{"required_px", "--max-uncertainty"}, {"pose_requirement", "--required-sigma"}},
                           "--objective, --max-uncertainty or --working-pose");
      !s.ok()) {
    return s;
  }
  if (f.count < 0) return Status::Error("--count: must be >= 0 (0: the default)");
  return OptionsOfFlags(f.feasible, f.feasible_text, feasible);
}

// The listed candidates of --candidates, scored and ranked; those already used or that cannot be
// scored are reported on stderr and left out.
StatusOr<std::vector<RankedView>> RankListed(const NextViewFlags& f, const NextViewPlanner& planner,
                                             const std::vector<CalibrationView>& used) {
  StatusOr<std::vector<CalibrationView>> listed = CalibrationViewsFromCornersFile(f.candidates, planner.target());
  if (!listed.ok()) return listed.status().WithContext("--candidates");
  std::vector<RankedView> ranked;
  for (const CalibrationView& v : *listed) {
    if (std::any_of(used.begin(), used.end(), [&](const CalibrationView& u) { return u.name == v.name; })) continue;
    StatusOr<ViewOutlook> outlook = planner.WithView(v);
    if (!outlook.ok()) {
      std::fprintf(stderr, "p4pcal next-view: --candidates: %s\n", outlook.status().message().c_str());
      continue;
    }
    RankedView r;
    r.image = v.name;
    r.camera_from_target = outlook->camera_from_target;
    r.outlook = std::move(*outlook);
    ranked.push_back(std::move(r));
  }
  if (ranked.empty()) return Status::Error("--candidates: " + f.candidates + ": no view there can be scored (none new, or none posed)");
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const RankedView& a, const RankedView& b) { return a.outlook.objective < b.outlook.objective; });
  if (f.count > 0 && static_cast<int>(ranked.size()) > f.count) ranked.resize(f.count);
  return ranked;
}

std::vector<RankedView> FromSuggestions(ViewSuggestions suggested) {
  std::vector<RankedView> ranked;
  for (SuggestedView& s : suggested.views) {
    RankedView r;
    r.image = "sampled";
    r.camera_from_target = s.camera_from_target;
    r.outlook = std::move(s.outlook);
    ranked.push_back(std::move(r));
  }
  return ranked;
}

// The stop rule: for the projection objectives calibrate's own verdict at --max-uncertainty (the
// same grid and range as calibrate's), else the planner's objective of the calibration as it is.
bool Met(const NextViewFlags& f, const Calibration& c, const NextViewPlanner& planner, std::string* requirement) {
  const NextViewObjective objective = planner.options().objective;
  if (objective == NextViewObjective::kWorstProjection || objective == NextViewObjective::kMeanProjection) {
    if (!(f.max_uncertainty_px > 0)) return false;
    *requirement = "--max-uncertainty " + FormatNumber(f.max_uncertainty_px, 6) + " px";
    *requirement += " (calibrate's worst, on its " + std::to_string(c.projection_uncertainty[0].cols) + " x " +
                    std::to_string(c.projection_uncertainty[0].rows) + " grid: " +
                    FormatNumber(c.projection_uncertainty[0].Range().second, 4) + " px)";
    VerdictOptions options;
    options.max_uncertainty_px = f.max_uncertainty_px;
    StatusOr<Verdict> verdict = JudgeCalibration(c, options);
    return verdict.ok() && verdict->Failed(VerdictCheck::kProjectionUncertainty) == nullptr;
  }
  if (objective == NextViewObjective::kPose) *requirement = "--required-sigma " + f.required_sigma;
  if (objective == NextViewObjective::kParameters && f.objective.find('=') != std::string::npos) {
    *requirement = "--objective " + f.objective;
  }
  return planner.current().met;
}

void Print(const NextViewReport& r) {
  const char* unit = NextViewObjectiveUnit(r.options.objective);
  std::printf("%d views used; objective %s: now %s %s", r.views, NextViewObjectiveName(r.options.objective),
              FormatNumber(r.current.objective, 4).c_str(), unit);
  if (r.options.objective == NextViewObjective::kWorstProjection || r.options.objective == NextViewObjective::kMeanProjection) {
    // The grid is said: calibrate's map has its own (32 x 24 cells by default), whose worst cell differs.
    std::printf(" at %s mm, over %d x %d cells", FormatNumber(r.range_mm, 5).c_str(), r.options.grid_cols,
                r.options.grid_rows);
  }
  std::printf("\n");
  if (!r.requirement.empty()) {
    std::printf("%s: %s\n", r.requirement.c_str(), r.met ? "met: no further view is needed" : "not met yet");
  }
  std::vector<std::string> names;
  for (const RankedView& v : r.ranked) names.push_back(Printable(v.image));
  const int width = ColumnWidth(names, 5);
  std::printf("%4s %-*s %12s %7s %10s %7s %17s\n", "rank", width, "image", "expected", "gain", "distance", "tilt", "centre");
  for (size_t i = 0; i < r.ranked.size(); ++i) {
    const RankedView& v = r.ranked[i];
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& q : v.outline_px) centre += q / std::max<double>(1, v.outline_px.size());
    const double gain = r.current.objective > 0 ? 100 * (1 - v.outlook.objective / r.current.objective) : 0;
    std::printf("%4zu %-*s %9s %-2s %6.1f %% %7.0f mm %4.0f deg (%6.0f, %6.0f) px%s\n", i + 1, width, names[i].c_str(),
                FormatNumber(v.outlook.objective, 4).c_str(), unit, gain, v.distance_mm, v.tilt_deg, centre(0), centre(1),
                v.outlook.met ? "  meets" : "");
  }
}

// The picture's background: the last image whose view the calibration used (an unreadable or
// undetected last image is no picture of the scene), in the SVG itself as a JPEG data: URI at
// most 1280 px wide, so that the SVG is whole wherever it is moved; empty without images.
std::string BackgroundImage(const CalibrationSource& source, const Calibration& c) {
  for (size_t i = std::min(source.image_files.size(), c.views.size()); i-- > 0;) {
    if (!c.views[i].used) continue;
    cv::Mat image = cv::imread(source.image_files[i], cv::IMREAD_GRAYSCALE);
    if (image.empty()) continue;
    if (image.cols > 1280) cv::resize(image, image, cv::Size(), 1280.0 / image.cols, 1280.0 / image.cols, cv::INTER_AREA);
    std::vector<unsigned char> jpeg;
    if (!cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85})) continue;
    return "data:image/jpeg;base64," + Base64(std::string(jpeg.begin(), jpeg.end()));
  }
  return "";
}

// The report of the ranking, with the outlines of every view and candidate.
NextViewReport BuildReport(const NextViewFlags& f, const Calibration& c, const NextViewPlanner& planner,
                           const CalibrationSource& source, std::vector<RankedView> ranked) {
  NextViewReport r;
  r.options = planner.options();
  for (size_t i = 0; i < c.parameters.size(); ++i) {
    if (c.free[i]) r.parameters.push_back(c.parameters[i]);
  }
  r.camera = planner.camera();
  r.range_mm = planner.current().projection_uncertainty.range_mm;
  r.current = planner.current();
  r.met = Met(f, c, planner, &r.requirement);
  for (RankedView& v : ranked) {
    TargetGeometry(planner.target(), v.camera_from_target, &v.distance_mm, &v.tilt_deg);
    v.outline_px = TargetOutlinePx(r.camera, planner.target(), v.camera_from_target);
  }
  r.ranked = std::move(ranked);
  for (const Pose& pose : planner.view_poses()) r.view_outlines.push_back(TargetOutlinePx(r.camera, planner.target(), pose));
  r.views = static_cast<int>(r.view_outlines.size());
  if (!f.picture.empty()) r.background_image = BackgroundImage(source, c);
  return r;
}

Status CheckOutputs(const NextViewFlags& f, const std::vector<std::string>& image_files) {
  std::vector<NamedFile> inputs = {{"--target", f.input.target_spec}, {"--corners", f.input.corners},
                                   {"--candidates", f.candidates}, {"--pose-target", f.pose_target}};
  for (const std::string& image : image_files) inputs.push_back({"--images", image});
  std::vector<NamedFile> outputs;
  if (!f.csv.empty()) outputs.push_back({"--csv", f.csv});
  if (!f.output.empty()) outputs.push_back({"--output", f.output});
  if (!f.picture.empty()) outputs.push_back({"--picture", f.picture});
  return CheckOutputFiles(inputs, outputs);
}

// Ranks the candidates of the calibration of `source`, writes and prints the ranking; the exit status.
int Rank(const NextViewFlags& f, const CalibrateOptions& calibrate, NextViewOptions next, const FeasiblePoses& feasible,
         const CalibrationSource& source) {
  StatusOr<Calibration> c = Calibrate(source.target, source.width_px, source.height_px, source.views, calibrate);
  if (!c.ok()) return Fail(kCommand, c.status().message(), c.status().kind() == StatusKind::kUndetermined ? kExitNotDetermined : kExitFailure);
  if (!(c->sigma_px >= kMinPixelSigmaPx)) {
    return Fail(kCommand, "the views fit exactly (pixel sigma 0): give --pixel-sigma, the image noise in px", kExitFailure);
  }
  next.range_mm = c->projection_uncertainty.empty() ? 0.0 : c->projection_uncertainty[0].range_mm;
  StatusOr<NextViewPlanner> planner = NextViewPlanner::Create(*c, next);
  if (!planner.ok()) return Fail(kCommand, planner.status().message(), kExitFailure);
  StatusOr<std::vector<RankedView>> ranked = Status::Error("");
  if (!f.candidates.empty()) {
    ranked = RankListed(f, *planner, source.views);
  } else {
    StatusOr<ViewSuggestions> suggested = SuggestViews(*planner, feasible, f.count > 0 ? f.count : 5,
                                                         {1, TerminalProgress(kCommand, "poses")});
    ranked = suggested.ok() ? StatusOr<std::vector<RankedView>>(FromSuggestions(std::move(*suggested))) : suggested.status();
  }
  if (!ranked.ok()) return Fail(kCommand, ranked.status().message(), kExitFailure);
  const NextViewReport report = BuildReport(f, *c, *planner, source, std::move(*ranked));
  std::vector<std::pair<std::string, std::string>> files;
  if (!f.csv.empty()) files.emplace_back(f.csv, NextViewCsv(report));
  if (!f.output.empty()) files.emplace_back(f.output, NextViewYaml(report));
  if (!f.picture.empty()) files.emplace_back(f.picture, NextViewSvg(report));
  if (Status s = WriteFilesAtomically(files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  if (!f.quiet) Print(report);
  return report.requirement.empty() || report.met ? kExitOk : kExitRequirementNotMet;
}

}  // namespace

int RunNextView(const std::vector<std::string>& args) {
  NextViewFlags f;
  FlagParser flags(kCommand,
                   "Which view to take next: calibrates the views so far (as calibrate, the same flags), then ranks\n"
                   "candidate views by the objective the calibration would reach with each, to first order (the\n"
                   "information of the candidate's Jacobian at the current estimate; docs/next-view.md). The candidates\n"
                   "are sampled feasible poses refined by local search, or with --candidates the views of a corners file.\n"
                   "Target specs: " + std::string(kTargetSpecHelp) + ".\n"
                   "Exit status: 0 ranked (and the requirement met, when one is given: --max-uncertainty,\n"
                   "--required-sigma or required parameter sigmas); 1 bad input or nothing to rank; 2 bad flags;\n"
                   "3 ranked, the requirement not met yet; 4 the views do not determine the calibration.");
  AddFlags(&flags, &f);
  if (Status s = flags.Parse(args, &f.input.more_images); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (Status s = CheckCalibrationInputFlags(kCommand, f.input); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  CalibrateOptions calibrate;
  DetectOptions detect;
  NextViewOptions next;
  FeasiblePoses feasible;
  if (Status s = ParseOptions(f, &calibrate, &detect, &next, &feasible); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  int exit_code = kExitFailure;
  StatusOr<CalibrationSource> source = PrepareCalibrationSource(f.input, &exit_code);
  if (!source.ok()) return Fail(kCommand, source.status().message(), exit_code);
  if (Status s = CheckOutputs(f, source->image_files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  if (Status s = ReadCalibrationViews(kCommand, f.input, detect, f.quiet, &*source); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  return Rank(f, calibrate, next, feasible, *source);
}

}  // namespace p4pcal::cli
