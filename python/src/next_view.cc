// SPDX-License-Identifier: Apache-2.0
// p4pcal.next_view: which view to take next after a calibration.
#include <algorithm>

#include "binding.h"
#include "options.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/calibration/next_view.h"

namespace p4pcal::python {
namespace {

// One ranked candidate as a dict: `p4pcal next-view --output`'s fields.
py::dict CandidateDict(int rank, const std::string& image, const ViewOutlook& o, const NextViewPlanner& planner) {
  py::dict d;
  d["rank"] = rank;
  d["image"] = image;
  d["expected_objective"] = o.objective;
  d["met"] = o.met;
  d["n_points"] = o.n_points;
  double distance = 0, tilt = 0;
  TargetGeometry(planner.target(), o.camera_from_target, &distance, &tilt);
  d["distance_mm"] = distance;
  d["tilt_deg"] = tilt;
  const Attitude a = o.camera_from_target.attitude();
  d["attitude_deg"] = Eigen::Vector3d(DegFromRad(a.azimuth_rad), DegFromRad(a.pitch_rad), DegFromRad(a.roll_rad));
  d["translation_mm"] = Eigen::Vector3d(o.camera_from_target.translation_mm);
  const std::vector<Eigen::Vector2d> outline = TargetOutlinePx(planner.camera(), planner.target(), o.camera_from_target);
  d["outline_px"] = PointsArray(outline);
  return d;
}

py::dict NextViewBinding(const CalibrationResult& r, const py::object& target_arg, const py::object& objective,
                         const py::object& candidates, const py::object& count_arg, const py::object& max_uncertainty_px,
                         const py::object& feasible_arg, const py::kwargs& overrides) {
  const Target target = TargetArg(target_arg);
  if (target.target.points_mm != r.target.points_mm) InvalidArgument("target: not the calibration's target");
  const int count = static_cast<int>(IntegerArg(count_arg, "count", 0, 1000000));  // 0: the default
  FeasiblePoses feasible = OptionsArg<FeasiblePoses>(feasible_arg, "feasible", "FeasiblePoses");
  ApplyKeywords(FeasiblePosesFields(), overrides, "next_view", &feasible);
  NextViewOptions next;
  Check(ParseNextViewObjective(StringArg(objective, "objective"), r.calibration.model, &next));
  next.required_px = NumberArg(max_uncertainty_px, "max_uncertainty_px", 0, -1, "a finite number >= 0 px (0: none)");
  next.range_mm = r.calibration.projection_uncertainty.empty() ? 0.0 : r.calibration.projection_uncertainty[0].range_mm;
  const NextViewPlanner planner = Take(NextViewPlanner::Create(r.calibration, next));
  std::vector<std::pair<std::string, ViewOutlook>> ranked;
  if (!candidates.is_none()) {
    int index = 0;
    for (const py::handle& v : candidates) {
      CalibrationView view;
      view.name = "candidate " + std::to_string(index);
      view.pixels_px = PixelsArg(v, "candidates[" + std::to_string(index++) + "]");
      ranked.emplace_back(view.name, Take(planner.WithView(view)));
    }
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.second.objective < b.second.objective; });
    if (count > 0 && static_cast<int>(ranked.size()) > count) ranked.resize(count);
  } else {
    const ViewSuggestions suggested = Take(Interruptible::Run([&](const CancelFlag* cancel) {
      return SuggestViews(planner, feasible, count > 0 ? count : 5, {1, nullptr, cancel});
    }));
    for (const SuggestedView& v : suggested.views) ranked.emplace_back("sampled", v.outlook);
  }
  py::dict d;
  d["objective"] = NextViewObjectiveName(next.objective);
  d["unit"] = NextViewObjectiveUnit(next.objective);
  d["current_objective"] = planner.current().objective;
  d["met"] = planner.current().met;
  py::list list;
  for (size_t i = 0; i < ranked.size(); ++i) list.append(CandidateDict(static_cast<int>(i) + 1, ranked[i].first, ranked[i].second, planner));
  d["candidates"] = list;
  return d;
}

}  // namespace

void BindNextView(py::module_& m) {
  BindOptions(m, "FeasiblePoses", FeasiblePosesFields(),
              "The poses next_view samples from (the CLI's flags: the same names with '-' and without the unit, "
              "max_tilt_deg is --max-tilt).");
  m.def("next_view", &NextViewBinding, py::arg("calibration"), py::arg("target"), py::kw_only(),
        py::arg("objective") = "worst", py::arg("candidates") = py::none(), py::arg("count") = 0,
        py::arg("max_uncertainty_px") = 0.0, py::arg("feasible") = py::none(),
        "`p4pcal next-view`: which view to take next after `calibration` (p4pcal.calibrate's result) of `target`. "
        "objective: worst or mean (projection uncertainty at the calibration's working range, px), or parameter "
        "names with optional required sigmas ('fx,cx', 'fx=0.5,k1=0.002': the largest sigma over its requirement "
        "or its current value). candidates: a list of n x 2 pixel arrays (frames not yet used) to rank, or None: "
        "`samples` feasible poses (target centre min_distance_mm..max_distance_mm away, 0: from the views; tilt up "
        "to max_tilt_deg) refined by local search: a FeasiblePoses as feasible=, its fields also as keywords. count: how many to return (0: 5 sampled, or every candidate). "
        "Returns a dict: objective, unit, current_objective, met (with max_uncertainty_px > 0, or required "
        "sigmas), and candidates best first (rank, image, expected_objective, met, n_points, distance_mm, tilt_deg, "
        "attitude_deg, translation_mm, outline_px: where the target should appear, px).");
}

}  // namespace p4pcal::python
