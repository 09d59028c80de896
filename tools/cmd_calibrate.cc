// SPDX-License-Identifier: Apache-2.0
// p4pcal calibrate: intrinsics with their covariance from images (or corners) of a planar target.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "calibrate_rig.h"
#include "calibration_input.h"
#include "commands.h"
#include "p4pcal/analysis/judged_calibration.h"
#include "p4pcal/analysis/model_choice.h"
#include "p4pcal/analysis/verdict.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/camera.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/formats/calibration_report.h"
#include "p4pcal/formats/calibration_views.h"
#include "p4pcal/formats/camera_file.h"
#include "p4pcal/formats/corners_file.h"
#include "p4pcal/formats/target_spec.h"
#include "p4pcal/vision/detect.h"
#include "p4pcal/vision/image_pose.h"

namespace p4pcal::cli {
namespace {

constexpr const char* kCommand = "calibrate";

void PrintSummary(const Calibration& c) {
  int used = 0;
  for (const CalibratedView& v : c.views) used += v.used ? 1 : 0;
  std::printf("model %s, %d of %zu views, %d points, %d outliers dropped\n", CameraModelName(c.model), used,
              c.views.size(), c.n_points, c.n_outliers);
  std::printf("RMS reprojection error %.4f px; pixel sigma %.4f px (%s, %d degrees of freedom)\n", c.rms_px,
              c.sigma_px, c.sigma_estimated ? "estimated" : "given", c.degrees_of_freedom);
  if (!c.note.empty()) std::printf("note: %s\n", c.note.c_str());
  if (c.camera.spline) {
    const SplinedModel& m = c.camera.spline->model;
    std::printf("splined grid %s (--model splined:%d:%d:%d:%s), %d knots (%zu parameters); core held at the %s fit "
                "(RMS %.4f px); regularisation %.2g of the cost\n",
                m.Name().c_str(), m.order, m.nx, m.ny, FormatNumber(m.fov_x_deg).c_str(), m.nx * m.ny, c.camera.spline->knots.size(),
                c.spline_start ? CameraModelName(c.spline_start->model) : "lean", c.spline_start ? c.spline_start->rms_px : 0.0,
                c.regularization_share);
  }
  const IntrinsicParameters p = c.camera.Parameters();
  const Eigen::VectorXd sd = c.StdDev();
  const bool no_sigma = c.sigma_px < kMinPixelSigmaPx;  // noise-free input: no standard deviation exists
  std::printf("%-4s %16s %12s\n", "", "value", "1-sigma");
  for (size_t i = 0; i < c.parameters.size(); ++i) {
    const int k = c.parameters[i];
    if (c.free[i] && no_sigma) {
      std::printf("%-4s %16.8g %12s\n", IntrinsicParameterName(k, c.camera.lens), p[k], "n/a");
    } else if (c.free[i]) {
      std::printf("%-4s %16.8g %12.4g\n", IntrinsicParameterName(k, c.camera.lens), p[k], sd(i));
    } else {
      std::printf("%-4s %16.8g %12s\n", IntrinsicParameterName(k, c.camera.lens), p[k], "held");
    }
  }
  if (c.rms_without_warp_px > 0) {
    std::printf("board warp k_x %.4g +- %.2g mm, k_y %.4g +- %.2g mm (RMS %.4f px without it)\n", c.board_warp_mm(0),
                std::sqrt(c.board_warp_covariance(0, 0)), c.board_warp_mm(1), std::sqrt(c.board_warp_covariance(1, 1)),
                c.rms_without_warp_px);
  }
  for (const ProjectionUncertainty& u : c.projection_uncertainty) {
    if (no_sigma) break;
    const auto [lo, hi] = u.Range();
    std::printf("projection uncertainty %s: %.3g .. %.3g px over %d x %d cells\n",
                std::isfinite(u.range_mm) ? ("at " + FormatNumber(u.range_mm, 4) + " mm").c_str() : "at infinity", lo, hi,
                u.cols, u.rows);
  }
}

// The flags' values, as given.
struct CalibrateFlags {
  CalibrationInputFlags input;
  std::string output, csv, report, ros, kalibr, kalibr_topic, basalt, mrcal, save_corners;
  bool quiet = false;
  VerdictOptions verdict;  // the table's flags (VerdictOptionFields) bind to it
  OptionFlags<VerdictOptions> verdict_text;
  RigFlags rig;

  bool is_rig() const { return !rig.cameras.empty(); }
};

void AddFlags(FlagParser* flags, CalibrateFlags* f) {
  AddCalibrationInputFlags(flags, &f->input);
  flags->AddString("output", &f->output, "camera file to write, OpenCV FileStorage YAML (required)");
  flags->AddString("ros", &f->ros, "also write a ROS camera_info YAML here (not for ds)");
  flags->AddString("kalibr", &f->kalibr, "also write a Kalibr camchain YAML here (cam0; pinhole, opencv4, kb4 or ds); with --camera every camera, T_cn_cnm1 in metres");
  flags->AddString("kalibr-topic", &f->kalibr_topic,
                   "with --kalibr: the camera's ROS topic, written as cam0's rostopic (Kalibr's IMU-camera tool "
                   "reads it), e.g. /cam0/image_raw", "TOPIC");
  flags->AddString("basalt", &f->basalt, "also write a Basalt calibration JSON here (pinhole, kb4 or ds); with --camera every camera, T_imu_cam in metres from the reference");
  flags->AddString("mrcal", &f->mrcal, "also write an mrcal .cameramodel here (pinhole, opencv4, opencv5, opencv8 or splined)");
  flags->AddString("csv", &f->csv, "write one row per view here (angles deg, lengths mm, px)");
  flags->AddString("report", &f->report, "directory for the report: residuals, histogram, coverage, uncertainty map (SVG), report.md");
  flags->AddString("save-corners", &f->save_corners, "write the detections in mrcal's corners-cache format here");
  flags->AddBool("quiet", &f->quiet, "no summary and no verdict on stdout");
  // The verdict's thresholds from its table: flag, help and default together.
  AddOptionFlags(flags, VerdictOptionFields(), &f->verdict, &f->verdict_text);
  AddRigFlags(flags, &f->rig);
}

// Which flags go together; a usage error naming them otherwise.
Status CheckFlagCombination(const CalibrateFlags& f) {
  if (f.output.empty()) return Status::Error("--output is required (see p4pcal calibrate --help)");
  if (f.is_rig()) {
    for (const auto& [flag, value] : std::vector<std::pair<const char*, std::string>>{
             {"--ros", f.ros}, {"--kalibr-topic", f.kalibr_topic}, {"--mrcal", f.mrcal}, {"--csv", f.csv},
             {"--save-corners", f.save_corners}}) {
      if (!value.empty()) {
        return Status::Error(std::string(flag) + ": not written for a rig yet (--output, --opencv-stereo, --kalibr, --basalt and --report are)");
      }
    }
    if (CommonModel(f.input.model) == "auto") return Status::Error("--model auto: not for a rig yet (give the model)");
    if (f.input.target_spec.empty()) return Status::Error("--target is required (see p4pcal calibrate --help)");
    return Status::Ok();
  }
  if (!f.rig.opencv_stereo.empty()) return Status::Error("--opencv-stereo: goes with two --camera");
  return CheckCalibrationInputFlags(kCommand, f.input);
}

Status ParseOptions(const CalibrateFlags& f, CalibrateOptions* options, DetectOptions* detect, VerdictOptions* verdict) {
  if (Status s = ParseCalibrationInputOptions(f.input, options, detect); !s.ok()) return s;
  const CameraModel m = options->model;
  if (m == CameraModel::kSplined && (!f.ros.empty() || !f.kalibr.empty() || !f.basalt.empty())) {
    return Status::Error(std::string(!f.ros.empty() ? "--ros: ROS camera_info" : !f.kalibr.empty() ? "--kalibr: Kalibr" : "--basalt: Basalt") +
                         " has no splined model (write --output's p4pcal file or --mrcal)");
  }
  if (!f.ros.empty() && m == CameraModel::kDs) {
    return Status::Error("--ros: ROS camera_info has no double sphere model (write --output's OpenCV YAML or --kalibr)");
  }
  if (!f.basalt.empty() && m != CameraModel::kPinhole && LensOf(m) == LensModel::kBrownConrady) {
    return Status::Error("--basalt: Basalt has no Brown-Conrady distortion (calibrate with --model kb4, ds or pinhole)");
  }
  if (f.input.model == "auto" && (!f.kalibr.empty() || !f.basalt.empty())) {
    return Status::Error(std::string(f.kalibr.empty() ? "--basalt" : "--kalibr") +
                         ": with --model auto the kept model may have coefficients that file cannot hold (give the model)");
  }
  if (!f.mrcal.empty() && LensOf(m) != LensModel::kBrownConrady && m != CameraModel::kSplined) {
    return Status::Error(std::string("--mrcal: mrcal has no ") + f.input.model +
                         " model (calibrate with --model pinhole, opencv4, opencv5, opencv8 or splined)");
  }
  if (!f.kalibr_topic.empty() && f.kalibr.empty()) return Status::Error("--kalibr-topic: goes with --kalibr");
  if (!f.kalibr.empty() && (m == CameraModel::kOpenCv5 || m == CameraModel::kOpenCv8)) {
    return Status::Error(std::string("--kalibr: Kalibr's radtan model has k1 k2 p1 p2 only, the ") + f.input.model +
                         " model more (calibrate with --model opencv4, kb4 or ds)");
  }
  return OptionsOfFlags(f.verdict, f.verdict_text, verdict);
}

// Every output is checked before any work (writable, neither an input nor another output), and
// all are written together at the end. Creates the report directory.
Status CheckOutputs(const CalibrateFlags& f, const std::vector<std::string>& image_files) {
  std::vector<NamedFile> inputs = {{"--target", f.input.target_spec}, {"--corners", f.input.corners}};
  for (const std::string& image : image_files) inputs.push_back({"--images", image});
  std::vector<NamedFile> outputs = {{"--output", f.output}};
  if (!f.ros.empty()) outputs.push_back({"--ros", f.ros});
  if (!f.kalibr.empty()) outputs.push_back({"--kalibr", f.kalibr});
  if (!f.basalt.empty()) outputs.push_back({"--basalt", f.basalt});
  if (!f.mrcal.empty()) outputs.push_back({"--mrcal", f.mrcal});
  if (!f.csv.empty()) outputs.push_back({"--csv", f.csv});
  if (!f.save_corners.empty()) outputs.push_back({"--save-corners", f.save_corners});
  if (!f.report.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(f.report, ec);
    if (ec || !std::filesystem::is_directory(f.report)) {
      return Status::Error(f.report + ": cannot create the report directory" + (ec ? ": " + ec.message() : std::string()));
    }
    for (const char* name : kCalibrationReportFiles) {
      outputs.push_back({"--report", (std::filesystem::path(f.report) / name).string()});
    }
  }
  if (!f.save_corners.empty()) {
    for (const std::string& image : image_files) {
      if (image.find_first_of(" \t\n\r") != std::string::npos) {
        return Status::Error(image + ": --save-corners: the corners-cache format cannot hold a file name with whitespace");
      }
    }
  }
  return CheckOutputFiles(inputs, outputs);
}

// Every output file's path and contents; no camera file when the views do not determine it.
std::vector<std::pair<std::string, std::string>> OutputFiles(const CalibrateFlags& f, const Calibration& c,
                                                             const Verdict& verdict, const PlanarTarget& target,
                                                             const std::vector<CalibrationView>& views) {
  const CameraCalibrationInfo info = c.Info();
  std::vector<std::pair<std::string, std::string>> files;
  if (CameraFileAllowed(verdict).ok()) {
    files.emplace_back(f.output, OpenCvCameraYaml(c.camera, &info, &verdict));
    // ParseOptions refused the models these files cannot hold.
    if (!f.ros.empty()) files.emplace_back(f.ros, RosCameraInfoYaml(c.camera, std::filesystem::path(f.output).stem().string()).value());
    if (!f.kalibr.empty()) files.emplace_back(f.kalibr, KalibrCamchainYaml(c.camera, f.kalibr_topic).value());
    if (!f.basalt.empty()) files.emplace_back(f.basalt, BasaltCalibrationJson(c.camera).value());
    if (!f.mrcal.empty()) files.emplace_back(f.mrcal, MrcalCameramodelText(c.camera).value());
  }
  if (!f.csv.empty()) files.emplace_back(f.csv, CalibrationViewsCsv(c));
  if (!f.save_corners.empty()) {
    std::vector<CornersFileImage> detected;
    for (const CalibrationView& v : views) detected.push_back({v.name, v.status == DetectionStatus::kOk, v});
    files.emplace_back(f.save_corners, CornersFileText(detected));
  }
  if (!f.report.empty()) {
    for (const ReportFile& file : CalibrationReport(c, target, &verdict)) {
      files.emplace_back((std::filesystem::path(f.report) / file.name).string(), file.contents);
    }
  }
  return files;
}

// The verdict block: the headline, then every finding that is not ok with its action.
void PrintVerdict(const Verdict& verdict) {
  std::printf("verdict: %s\n", Printable(verdict.headline).c_str());
  int ok = 0;
  for (const Finding& finding : verdict.findings) {
    if (finding.severity == Severity::kOk) {
      ++ok;
      continue;
    }
    std::printf("  %-7s %s: %s\n          -> %s\n", SeverityName(finding.severity), finding.name(),
                Printable(finding.summary).c_str(), Printable(finding.action).c_str());
  }
  std::printf("  %d of %zu checks ok\n", ok, verdict.findings.size());
}

// Writes the outputs, prints the summary and the verdict; the exit status.
int Finish(const CalibrateFlags& f, const Calibration& c, const Verdict& verdict, const PlanarTarget& target,
           const std::vector<CalibrationView>& views) {
  std::vector<ViewNote> unused;
  for (const CalibratedView& v : c.views) {
    if (v.LeftOut()) unused.push_back({v.name, "not used: " + v.message});
  }
  ReportViews(kCommand, unused, f.quiet);
  if (Status s = WriteFilesAtomically(OutputFiles(f, c, verdict, target, views)); !s.ok()) {
    return Fail(kCommand, s.message(), kExitFailure);
  }
  if (!f.quiet) {
    PrintSummary(c);
    PrintVerdict(verdict);
  }
  if (Status s = CameraFileAllowed(verdict); !s.ok()) return Fail(kCommand, s.message(), kExitNotDetermined);
  if (const Finding* failed = verdict.Failed(VerdictCheck::kProjectionUncertainty); failed && failed->failure_means == Usability::kRequirementNotMet) {
    return Fail(kCommand, "requirement not met: " + failed->summary, kExitRequirementNotMet);
  }
  // The user's own gate above answers first; then a failure of the uncertainty claim.
  if (verdict.usability() == Usability::kNotUsableYet) {
    for (const Finding& failed : verdict.findings) {
      if (failed.severity == Severity::kFailure && failed.failure_means == Usability::kNotUsableYet) {
        return Fail(kCommand, "not usable yet: " + failed.summary + ": " + failed.action, kExitNotUsableYet);
      }
    }
  }
  return kExitOk;
}

// --model auto: the candidates' comparison on stdout (model_choice.h), the kept one's calibration.
StatusOr<JudgedCalibration> CalibrateAuto(const CalibrateFlags& f, const CalibrationSource& source, const CalibrateOptions& options,
                                    const VerdictOptions& verdict) {
  StatusOr<ModelChoice> choice = ChooseCameraModel(source.target, source.width_px, source.height_px, source.views, options,
                                                   verdict.significance);
  if (!choice.ok()) return choice.status();
  if (!f.quiet) {
    std::printf("model     parameters  RMS px    sigma px  worst uncertainty px  F test against the next richer  diff from kept (median px, p95 sigma)\n");
    for (size_t i = 0; i < choice->candidates.size(); ++i) {
      const ModelCandidate& m = choice->candidates[i];
      if (!m.calibration) {
        std::printf("%-9s not calibrated: %s\n", CameraModelName(m.model), Printable(m.status.message()).c_str());
        continue;
      }
      const Calibration& c = *m.calibration;
      const std::string test = m.p_against_richer.empty() ? "-" : "F " + FormatNumber(m.f_against_richer[0], 3) + ", p " +
                                                                      FormatNumber(m.p_against_richer[0], 2);
      const std::string diff = static_cast<int>(i) == choice->chosen ? "kept" : FormatNumber(m.diff_median_px, 2) + ", " +
                                                                                   FormatNumber(m.diff_p95_sigmas, 2);
      std::printf("%-9s %-11d %-9s %-9s %-21s %-31s %s\n", CameraModelName(m.model), c.n_parameters,
                  FormatNumber(c.rms_px, 4).c_str(), FormatNumber(c.sigma_px, 4).c_str(),
                  FormatNumber(m.worst_uncertainty_px, 3).c_str(), test.c_str(), diff.c_str());
    }
    std::printf("%s\n\n", Printable(choice->summary).c_str());
  }
  Calibration kept = std::move(*choice->candidates[choice->chosen].calibration);
  StatusOr<Verdict> judged = JudgeCalibrationOf(source.target, source.views, options, kept, verdict);
  if (!judged.ok()) return judged.status();
  return JudgedCalibration{std::move(kept), std::move(*judged)};
}

}  // namespace

int RunCalibrate(const std::vector<std::string>& args) {
  CalibrateFlags f;
  FlagParser flags(kCommand,
                   "Intrinsic calibration from images of a planar target: Zhang's closed-form start, one\n"
                   "Ceres problem over the intrinsics and every view's pose, and the intrinsics' covariance\n"
                   "(the poses marginalised). Writes an OpenCV FileStorage camera file that `p4pcal pose`\n"
                   "and cv::FileStorage read, with the covariance that `pose` and `budget` carry on.\n"
                   "Target specs: " + std::string(kTargetSpecHelp) + ".\n"
                   "Ends with a verdict: is the calibration good enough, and if not, what to do (docs/verdict.md);\n"
                   "the camera file carries it as `verdict`.\n"
                   "A rig: --camera NAME=GLOB twice or more (the reference first) calibrates every camera, then all\n"
                   "together with each camera's pose from the reference and their joint covariance (--output: the\n"
                   "rig file; docs/rig.md).\n"
                   "Exit status: 0 calibrated (the verdict may warn); 1 nothing could be calibrated (reason on\n"
                   "stderr); 2 bad flags; 3 calibrated, but the projection uncertainty at the working range\n"
                   "exceeds --max-uncertainty (every file written); 4 the views do not determine the focal\n"
                   "length or principal point (no camera file written; --csv and --report are); 5 calibrated, but\n"
                   "not usable yet: the projection uncertainty is above 1 px over most of the image, or the model\n"
                   "misses by more than 3 times it somewhere (every file written; the verdict says what to do).");
  AddFlags(&flags, &f);
  if (Status s = flags.Parse(args, &f.input.more_images); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (flags.help_requested()) return flags.PrintHelp();
  if (Status s = CheckFlagCombination(f); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  CalibrateOptions options;
  DetectOptions detect;
  VerdictOptions verdict_options;
  if (Status s = ParseOptions(f, &options, &detect, &verdict_options); !s.ok()) return Fail(kCommand, s.message(), kExitUsage);
  if (f.is_rig()) {
    return CalibrateRigCommand(kCommand, f.rig, f.input, options, detect, verdict_options, {f.output, f.kalibr, f.basalt, f.report}, f.quiet);
  }
  int exit_code = kExitFailure;
  StatusOr<CalibrationSource> source = PrepareCalibrationSource(f.input, &exit_code);
  if (!source.ok()) return Fail(kCommand, source.status().message(), exit_code);
  if (Status s = CheckOutputs(f, source->image_files); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  if (Status s = ReadCalibrationViews(kCommand, f.input, detect, f.quiet, &*source); !s.ok()) return Fail(kCommand, s.message(), kExitFailure);
  StatusOr<JudgedCalibration> c = f.input.model == "auto"
                                       ? CalibrateAuto(f, *source, options, verdict_options)
                                       : CalibrateAndJudge(source->target, source->width_px, source->height_px,
                                                           source->views, options, verdict_options);
  if (!c.ok()) return Fail(kCommand, c.status().message(), c.status().kind() == StatusKind::kUndetermined ? kExitNotDetermined : kExitFailure);
  return Finish(f, c->calibration, c->verdict, source->target, source->views);
}

}  // namespace p4pcal::cli
