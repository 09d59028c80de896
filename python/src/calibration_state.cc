// SPDX-License-Identifier: Apache-2.0
// A Calibration's solve, and its pickle as what made it (binding.h).
#include <utility>

#include "binding.h"
#include "p4pcal/base/io.h"
#include "p4pcal/analysis/judged_calibration.h"

namespace p4pcal::python {
namespace {

constexpr int kStateVersion = 1;

py::tuple ViewState(const CalibrationView& v) {
  py::list pixels;  // x0, y0, x1, y1, ...: doubles pickle exactly
  for (const Eigen::Vector2d& p : v.pixels_px) {
    pixels.append(p(0));
    pixels.append(p(1));
  }
  return py::make_tuple(v.name, pixels, v.relative_sigma, v.status, v.message);
}

CalibrationView ViewFromState(const py::handle& state) {
  const py::tuple t = py::cast<py::tuple>(state);
  if (t.size() != 5) throw py::type_error("a pickled Calibration's view holds (name, pixels, relative sigma, status, message)");
  CalibrationView v;
  v.name = StringArg(t[0], "view name");
  const std::vector<double> xy = py::cast<std::vector<double>>(t[1]);
  if (xy.size() % 2 != 0) throw py::type_error("a pickled Calibration's view pixels: an odd count of coordinates");
  for (size_t k = 0; k < xy.size(); k += 2) v.pixels_px.emplace_back(xy[k], xy[k + 1]);
  v.relative_sigma = py::cast<std::vector<double>>(t[2]);
  v.status = StringArg(t[3], "view status");
  v.message = StringArg(t[4], "view message");
  return v;
}

py::tuple OptionsState(const CalibrateOptions& o) {
  if (o.initial) throw py::type_error("a Calibration started from a given camera cannot be pickled");
  // A splined model's grid when given (nx 0: the default rule, which the same views give again).
  std::string model = CameraModelName(o.model);
  if (o.model == CameraModel::kSplined && o.splined.nx != 0) {
    model += ":" + std::to_string(o.splined.order) + ":" + std::to_string(o.splined.nx) + ":" + std::to_string(o.splined.ny) +
             ":" + FormatNumber(o.splined.fov_x_deg);
  }
  return py::make_tuple(model, o.fix_aspect_ratio, o.fix_principal_point, o.zero_tangent, o.fix,
                        o.board_warp, o.outlier_sigma, o.max_outlier_passes, o.pixel_sigma_px, o.max_iterations,
                        o.keep_duplicates, o.uncertainty_grid_cols, o.uncertainty_grid_rows,
                        o.working_range_mm, CameraModelName(o.spline_start));
}

CalibrateOptions OptionsFromState(const py::handle& state) {
  const py::tuple t = py::cast<py::tuple>(state);
  if (t.size() != 15) throw py::type_error("a pickled Calibration's options hold 15 fields");
  CalibrateOptions o;
  o.model = Take(ParseCameraModel(StringArg(t[0], "model"), &o.splined));
  o.spline_start = Take(ParseCameraModel(StringArg(t[14], "spline_start")));
  o.fix_aspect_ratio = py::cast<bool>(t[1]);
  o.fix_principal_point = py::cast<bool>(t[2]);
  o.zero_tangent = py::cast<bool>(t[3]);
  o.fix = py::cast<std::vector<std::string>>(t[4]);
  o.board_warp = py::cast<bool>(t[5]);
  o.outlier_sigma = py::cast<double>(t[6]);
  o.max_outlier_passes = py::cast<int>(t[7]);
  o.pixel_sigma_px = py::cast<double>(t[8]);
  o.max_iterations = py::cast<int>(t[9]);
  o.keep_duplicates = py::cast<bool>(t[10]);
  o.uncertainty_grid_cols = py::cast<int>(t[11]);
  o.uncertainty_grid_rows = py::cast<int>(t[12]);
  o.working_range_mm = py::cast<double>(t[13]);
  Check(o.Validate());
  return o;
}

py::tuple VerdictOptionsState(const VerdictOptions& o) {
  return py::make_tuple(o.max_uncertainty_px, o.warn_uncertainty_px, o.max_relative_sigma, o.warn_relative_sigma,
                        o.significance, o.min_pattern_px, o.min_views, o.view_rms_factor, o.same_pose_px,
                        o.max_uncertain_share);
}

VerdictOptions VerdictOptionsFromState(const py::handle& state) {
  const py::tuple t = py::cast<py::tuple>(state);
  if (t.size() != 10) throw py::type_error("a pickled Calibration's verdict options hold 10 fields");
  VerdictOptions o;
  o.max_uncertainty_px = py::cast<double>(t[0]);
  o.warn_uncertainty_px = py::cast<double>(t[1]);
  o.max_relative_sigma = py::cast<double>(t[2]);
  o.warn_relative_sigma = py::cast<double>(t[3]);
  o.significance = py::cast<double>(t[4]);
  o.min_pattern_px = py::cast<double>(t[5]);
  o.min_views = py::cast<int>(t[6]);
  o.view_rms_factor = py::cast<double>(t[7]);
  o.same_pose_px = py::cast<double>(t[8]);
  o.max_uncertain_share = py::cast<double>(t[9]);
  Check(o.Validate());
  return o;
}

}  // namespace

CalibrationResult SolveCalibration(const Target& target, int width_px, int height_px, std::vector<CalibrationView> views,
                                   const CalibrateOptions& options, const VerdictOptions& verdict_options) {
  // One solve thread: the same numbers at any thread count (Ceres' threaded Schur elimination
  // differs in the last digits); the threads go to detection, as in `p4pcal calibrate`.
  CalibrateOptions solve = options;
  solve.run.threads = 1;
  JudgedCalibration judged = Take(Interruptible::Run([&](const CancelFlag* cancel) {
    CalibrateOptions watched = solve;
    watched.run.cancel = cancel;
    return CalibrateAndJudge(target.target, width_px, height_px, views, watched, verdict_options);
  }));
  return CalibrationResult{std::move(judged.calibration), target.target, std::move(judged.verdict), std::move(views), solve,
                           target.spec, target.file_text, verdict_options};
}

py::tuple CalibrationState(const CalibrationResult& r) {
  if (r.target_spec.empty()) throw py::type_error("a Calibration of a design's target cannot be pickled");
  py::list views;
  for (const CalibrationView& v : r.views) views.append(ViewState(v));
  return py::make_tuple(kStateVersion, py::make_tuple(r.target_spec, r.target_file_text),
                        py::make_tuple(r.calibration.camera.width_px, r.calibration.camera.height_px), views,
                        OptionsState(r.options), VerdictOptionsState(r.verdict_options));
}

CalibrationResult CalibrationFromState(const py::tuple& state) {
  if (state.size() != 6 || !py::isinstance<py::int_>(state[0]) || py::cast<int>(state[0]) != kStateVersion) {
    throw py::type_error("not a pickled p4pcal Calibration of this version (version " + std::to_string(kStateVersion) +
                         ": target, image size, views, options, verdict options)");
  }
  const py::tuple target_state = py::cast<py::tuple>(state[1]);
  const py::tuple size = py::cast<py::tuple>(state[2]);
  if (target_state.size() != 2 || size.size() != 2) throw py::type_error("a pickled Calibration: bad target or image size");
  const Target target = TargetFromState(StringArg(target_state[0], "spec"), StringArg(target_state[1], "file text"));
  std::vector<CalibrationView> views;
  for (const py::handle& v : py::cast<py::list>(state[3])) views.push_back(ViewFromState(v));
  return SolveCalibration(target, py::cast<int>(size[0]), py::cast<int>(size[1]), std::move(views),
                          OptionsFromState(state[4]), VerdictOptionsFromState(state[5]));
}

}  // namespace p4pcal::python
