// SPDX-License-Identifier: Apache-2.0
// A Calibration's solve, and its pickle as what made it (binding.h).
#include <utility>

#include "binding.h"
#include "options.h"
#include "p4pcal/base/io.h"
#include "p4pcal/analysis/judged_calibration.h"

namespace p4pcal::python {
namespace {

constexpr int kStateVersion = 2;  // 2: the options as dicts of their table's fields

py::tuple ViewState(const CalibrationView& v) {
  py::list pixels;  // x0, y0, x1, y1, ...: doubles pickle exactly
  for (const Eigen::Vector2d& p : v.pixels_px) {
    pixels.append(p(0));
    pixels.append(p(1));
  }
  return py::make_tuple(v.name, pixels, v.relative_sigma, DetectionStatusName(v.status), v.message);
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
  v.status = Take(ParseDetectionStatus(StringArg(t[3], "view status")));
  v.message = StringArg(t[4], "view message");
  return v;
}

py::dict OptionsState(const CalibrateOptions& o) {
  if (o.initial) throw py::type_error("a Calibration started from a given camera cannot be pickled");
  return FieldsState(CalibrateOptionFields(), o);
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
                        OptionsState(r.options), FieldsState(VerdictOptionFields(), r.verdict_options));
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
                          FieldsFromState(CalibrateOptionFields(), state[4], "a pickled Calibration's options"),
                          FieldsFromState(VerdictOptionFields(), state[5], "a pickled Calibration's verdict options"));
}

}  // namespace p4pcal::python
