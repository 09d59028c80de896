// SPDX-License-Identifier: Apache-2.0
// p4pcal.Design, load_design, seed_design, budget (BudgetRow), simulate (SimulationRow).
#include <limits>

#include "binding.h"
#include "options.h"
#include "p4pcal/analysis/budget.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/simulate.h"
#include "p4pcal/analysis/visibility.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/formats/budget_report.h"
#include "p4pcal/formats/simulation_report.h"
#include "tables.h"

namespace p4pcal::python {
namespace {

struct BudgetRowKind {};
struct SimulationRowKind {};

void ApplyEstimators(const py::object& estimators, SystemDesign* design) {
  if (estimators.is_none()) return;
  std::string names;
  if (py::isinstance<py::str>(estimators)) {
    names = StringArg(estimators, "estimators");
  } else {
    for (const py::handle& e : estimators) names += (names.empty() ? "" : ",") + StringArg(e, "estimators");
  }
  design->estimators = Take(ParseEstimatorList(names));
}

// visibility: None keeps the design's, else a spec (visibility.h: "all", "in_image:5", "points:0-11").
void ApplyVisibility(const py::object& visibility, SystemDesign* design) {
  if (visibility.is_none()) return;
  StatusOr<Visibility> parsed = Visibility::Parse(StringArg(visibility, "visibility"));
  Check(parsed.status().WithContext("visibility"));
  design->visibility = *parsed;
  Check(design->visibility.Validate(design->target).WithContext("visibility"));
}

py::object Budget(const Design& design, const py::object& estimators, const py::object& camera,
                  const py::object& visibility, bool as_columns) {
  SystemDesign d = design.design;
  ApplyEstimators(estimators, &d);
  ApplyVisibility(visibility, &d);
  if (!camera.is_none()) {
    if (!py::isinstance<Camera>(camera)) throw py::type_error("camera: expected a p4pcal.Camera or None");
    const Camera& c = camera.cast<const Camera&>();
    if (!c.Covariance()) InvalidArgument("camera: has no intrinsics covariance (a camera from p4pcal calibrate)");
    Check(ApplyCalibratedCamera(c.intrinsics(), *c.Covariance(), &d).WithContext("camera"));
  }
  const std::vector<p4pcal::Budget> budgets =
      Take(Interruptible::Run([&](const CancelFlag*) { return ComputeDesignBudgets(d); }));
  return TableObject<BudgetRowKind>(BudgetCells(budgets), as_columns);
}

py::object Simulate(const Design& design, const py::object& trials, const py::object& seed, const py::object& threads,
                    const py::object& noise_model,
                    const py::object& estimators, const py::object& visibility, bool as_columns) {
  SystemDesign d = design.design;
  ApplyEstimators(estimators, &d);
  ApplyVisibility(visibility, &d);
  SimulateOptions options;  // through the table: its names, checks and messages, the CLI's
  py::dict keywords;
  keywords["trials"] = trials;
  keywords["seed"] = seed;
  keywords["noise_model"] = noise_model;
  ApplyKeywords(SimulateOptionFields(), keywords, "simulate", &options);
  options.run.threads = ThreadsArg(threads);
  const std::vector<SimulationRow> rows = Take(Interruptible::Run([&](const CancelFlag* cancel) {
    SimulateOptions watched = options;
    watched.run.cancel = cancel;
    return p4pcal::Simulate(d, watched);
  }));
  return TableObject<SimulationRowKind>(SimulationCells(rows, options.noise_model), as_columns);
}

// The columns both tables open with.

void BindDesignClass(py::module_& m) {
  py::class_<Design>(m, "Design", "A rig design: camera, target, nominal poses, error sources (docs/config.md).")
      .def_property_readonly("camera", [](const Design& d) { return Camera{{d.design.camera, std::nullopt, std::nullopt}}; },
                             "the design's camera (px)")
      .def_property_readonly("target", [](const Design& d) { return Target{d.design.target, "", ""}; },
                             "the design's target (mm)")
      .def_property_readonly("attitudes_deg", [](const Design& d) {
        Eigen::MatrixXd a(d.design.attitudes.size(), 3);
        for (size_t i = 0; i < d.design.attitudes.size(); ++i) a.row(i) = d.design.attitudes[i].Vector().transpose() * DegFromRad(1.0);
        return a;
      }, "nominal attitudes, one (azimuth, pitch, roll) per row, deg")
      .def_property_readonly("translation_mm", [](const Design& d) -> Eigen::Vector3d { return d.design.translation_mm; },
                             "the nominal translation camera_from_target, mm")
      .def_property_readonly("visibility", [](const Design& d) { return d.design.visibility.Spec(); },
                             "the target points each nominal pose sees (docs/config.md visibility)")
      .def_property_readonly("estimators", [](const Design& d) {
        std::vector<std::string> names;
        for (Estimator e : d.design.estimators) names.push_back(EstimatorName(e));
        return names;
      }, "the estimators budgeted: paper, closed_form, refined")
      .def("__repr__", [](const Design& d) {
        return "<p4pcal.Design " + d.design.target.Describe() + ", " + std::to_string(d.design.camera.width_px) + "x" +
               std::to_string(d.design.camera.height_px) + " px, " + std::to_string(d.design.attitudes.size()) +
               " attitudes>";
      });
}

}  // namespace

void BindDesign(py::module_& m) {
  BindDesignClass(m);
  m.def("load_design", [](const py::object& path) { return Design{Take(LoadSystemDesign(StringArg(path, "path")))}; },
        py::arg("path"), "load_design(path) -> Design: a system-design YAML (docs/config.md), as `p4pcal budget --config` reads.");
  m.def("seed_design", [] { return Design{SeedDesign()}; },
        "seed_design() -> Design: the seed's Tables 1-2 (Zhu et al. 2018), data/zhu2018_table1.yaml.");

  BindRowClass<BudgetRowKind>(m, "BudgetRow", "A row of `p4pcal budget --csv`: one estimator, attitude, quantity and source.",
                              BudgetColumns());
  BindRowClass<SimulationRowKind>(m, "SimulationRow", "A row of `p4pcal simulate --csv`: Monte Carlo beside the budget.",
                                  SimulationColumns());

  m.def("budget", &Budget, py::arg("design"), py::arg("estimators") = py::none(), py::arg("camera") = py::none(),
        py::arg("visibility") = py::none(), py::arg("as_columns") = false,
        "The first-order error budget (seed eq. 12-22) per estimator, attitude, quantity and source: one BudgetRow "
        "per row of `p4pcal budget --csv` (angles deg, lengths mm); as_columns=True: a dict of numpy columns. "
        "estimators: names overriding the design's (\"paper\", \"closed_form\", \"refined\"); camera: a calibrated "
        "camera (of the design's image size) whose standard deviations of cx, cy (px) and fx, fy (%) replace the "
        "design's principal-point and focal-length errors; visibility: the points each pose sees, overriding the "
        "design's (\"all\", \"in_image\", \"in_image:MARGIN_PX\", \"points:0-11,24\").");
  m.def("simulate", &Simulate, py::arg("design"), py::arg("trials") = 10000, py::arg("seed") = 1,
        py::arg("threads") = 0, py::arg("noise_model") = "gaussian", py::arg("estimators") = py::none(),
        py::arg("visibility") = py::none(), py::arg("as_columns") = false,
        "Monte Carlo of the design beside the budget's prediction: one SimulationRow per row of `p4pcal simulate "
        "--csv` (angles deg, lengths mm); as_columns=True: a dict of numpy columns. The same seed gives the same "
        "numbers at any thread count (0: every core); noise_model gaussian, uniform or random_sign; visibility as "
        "for budget. Ctrl-C stops it within a block of trials (KeyboardInterrupt).");
}

}  // namespace p4pcal::python
