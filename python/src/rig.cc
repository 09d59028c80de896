// SPDX-License-Identifier: Apache-2.0
// Rigs (calibration/rig.h) and what they measure (analysis/triangulate.h): Rig, calibrate_rig,
// load_rig, triangulate.
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "binding.h"
#include "options.h"
#include "p4pcal/analysis/rig_budget.h"
#include "p4pcal/analysis/rig_verdict.h"
#include "p4pcal/analysis/triangulate.h"
#include "p4pcal/base/io.h"
#include "p4pcal/calibration/rig.h"
#include "p4pcal/formats/rig_file.h"
#include "p4pcal/formats/rig_views.h"
#include "p4pcal/formats/triangulation_report.h"

namespace p4pcal::python {

// A calibrated or loaded rig, with the rig file's text (calibrate_rig writes it as `p4pcal
// calibrate --camera --output` does; load_rig keeps the file's) from which its cameras are read.
struct RigResult {
  RigCalibration rig;
  std::string verdict_headline, verdict_severity;  // calibrate_rig's (and its pickle's); empty when loaded
  std::string text;

  int Index(const py::handle& name) const {
    const std::string n = StringArg(name, "name");
    const int c = rig.CameraIndex(n);
    if (c < 0) InvalidArgument("name: the rig has no camera '" + n + "'");
    return c;
  }
};

}  // namespace p4pcal::python

P4PCAL_INITIALISED_CASTER(p4pcal::python::RigResult)

namespace p4pcal::python {
namespace {

constexpr int kRigStateVersion = 1;

std::vector<RigCameraGlob> GlobsArg(const py::handle& cameras) {
  if (!py::isinstance<py::dict>(cameras)) {
    throw py::type_error("cameras: expected a dict of name -> glob with one * (the frame), the reference first");
  }
  std::vector<RigCameraGlob> globs;
  for (const auto& [name, glob] : py::reinterpret_borrow<py::dict>(cameras)) {
    globs.push_back(Take(ParseRigCameraGlob(StringArg(name, "cameras") + "=" + StringArg(glob, "cameras"))));
  }
  return globs;
}

// models: name -> model, the rest keep options' (CLI: --model NAME=M); priors: name -> Camera
// with its intrinsics' covariance, whose model the camera takes.
void CamerasModelsAndPriors(const py::object& models, const py::object& priors, std::vector<RigCamera>* cameras) {
  auto camera = [&](const std::string& name, const char* what) {
    auto at = std::find_if(cameras->begin(), cameras->end(), [&](const RigCamera& c) { return c.name == name; });
    if (at == cameras->end()) InvalidArgument(std::string(what) + ": no camera '" + name + "' in cameras");
    return at;
  };
  std::set<std::string> named;
  if (!models.is_none()) {
    for (const auto& [name, model] : py::reinterpret_borrow<py::dict>(models)) {
      const std::string n = StringArg(name, "models");
      const auto at = camera(n, "models");
      at->options.model = Take(ParseCameraModel(StringArg(model, "models[" + n + "]"), &at->options.splined));
      named.insert(n);
    }
  }
  if (!priors.is_none()) {
    for (const auto& [name, camera_arg] : py::reinterpret_borrow<py::dict>(priors)) {
      const std::string n = StringArg(name, "priors");
      const Camera prior = CameraArg(camera_arg);
      Check(SetRigCameraPrior(prior.file, named.count(n) > 0, &*camera(n, "priors")).WithContext("priors[" + n + "]"));
    }
  }
}

RigResult CalibrateRigBinding(const py::object& target_arg, const py::object& cameras_arg, const py::object& corners,
                              const py::object& image_size, const py::object& models, const py::object& priors,
                              bool hold_intrinsics,
                              const py::object& options_arg, const py::object& verdict_arg, const py::object& threads,
                              const py::object& detector, const py::kwargs& overrides) {
  const Target target = TargetArg(target_arg);
  const std::vector<RigCameraGlob> globs = GlobsArg(cameras_arg);
  CalibrateOptions options = OptionsArg<CalibrateOptions>(options_arg, "options", "CalibrateOptions");
  VerdictOptions verdict_options = OptionsArg<VerdictOptions>(verdict_arg, "verdict", "VerdictOptions");
  ApplyCalibrationKeywords(overrides, "calibrate_rig", &options, &verdict_options);
  const int workers = ThreadsArg(threads);
  std::vector<RigCamera> cameras;
  if (!corners.is_none()) {
    if (image_size.is_none()) InvalidArgument("image_size: (width, height) in px is needed with corners");
    const Eigen::MatrixXd size = MatrixArg(image_size, "image_size", 1, 2);
    const std::vector<std::pair<int, int>> sizes(globs.size(), {static_cast<int>(size(0)), static_cast<int>(size(1))});
    cameras = Take(RigCamerasFromCornersFile(globs, StringArg(corners, "corners"), target.target, sizes, options));
  } else {
    DetectOptions detect;
    detect.detector = DetectorArg(detector);
    cameras = Take(Interruptible::Run([&](const CancelFlag* cancel) {
      return RigCamerasFromImages(globs, target.target, detect, options, {workers, nullptr, cancel});
    }));
  }
  CamerasModelsAndPriors(models, priors, &cameras);
  RigOptions rig_options;
  rig_options.hold_intrinsics = hold_intrinsics;
  rig_options.pixel_sigma_px = options.pixel_sigma_px;
  RigResult out;
  out.rig = Take(Interruptible::Run([&](const CancelFlag* cancel) {
    RigOptions o = rig_options;
    o.run = {1, nullptr, cancel};
    return CalibrateRig(target.target, cameras, o);
  }));
  const RigVerdict verdict =
      Take(Interruptible::Run([&](const CancelFlag*) { return JudgeRig(target.target, cameras, out.rig, verdict_options); }));
  out.verdict_headline = verdict.headline;
  out.verdict_severity = SeverityName(verdict.severity());
  out.text = RigYaml(out.rig, &verdict);
  return out;
}

RigResult LoadRig(const py::object& path) {
  const std::string p = StringArg(path, "path");
  RigResult out;
  out.text = Take(ReadFile(p));
  out.rig = Take(ParseRigFile(out.text, p));
  return out;
}

std::vector<RigObservation> ObservationsArg(const py::handle& pixels) {
  if (py::isinstance<py::str>(pixels) || py::hasattr(pixels, "__fspath__")) {
    return Take(LoadRigObservationsCsv(StringArg(pixels, "pixels")));
  }
  std::vector<RigObservation> out;
  int row = 0;
  for (const py::handle& item : pixels) {
    const std::string where = "pixels[" + std::to_string(row++) + "]";
    const py::sequence s = py::reinterpret_borrow<py::sequence>(item);
    if (!py::isinstance<py::sequence>(item) || s.size() != 4) {
      throw py::type_error(where + ": expected (point, camera, x_px, y_px)");
    }
    out.push_back({StringArg(s[0], where), StringArg(s[1], where),
                   Eigen::Vector2d(NumberArg(s[2], where, -1e9, 1e9, "a pixel"), NumberArg(s[3], where, -1e9, 1e9, "a pixel"))});
  }
  return out;
}

py::dict TriangulateBinding(const RigResult& rig, const py::object& pixels, const py::object& sigma,
                            const py::object& lengths) {
  TriangulateOptions options;
  options.observation_sigma_px = sigma.is_none() ? 0.0 : NumberArg(sigma, "observation_sigma_px", 0.0, -1, "a number of px");
  const Triangulation t = Take(Triangulate(rig.rig, ObservationsArg(pixels), options));
  const int n = static_cast<int>(t.points.size());
  py::list names;
  py::array_t<double> position({n, 3}), total({n, 3, 3}), calibration({n, 3, 3}), observation({n, 3, 3});
  for (int i = 0; i < n; ++i) {
    const TriangulatedPoint& p = t.points[i];
    names.append(p.name);
    const Eigen::Matrix3d c = p.Covariance();
    for (int a = 0; a < 3; ++a) {
      position.mutable_at(i, a) = p.position_mm(a);
      for (int b = 0; b < 3; ++b) {
        total.mutable_at(i, a, b) = c(a, b);
        calibration.mutable_at(i, a, b) = p.calibration_covariance(a, b);
        observation.mutable_at(i, a, b) = p.observation_covariance(a, b);
      }
    }
  }
  Eigen::MatrixXd cross(3 * n, 3 * n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) cross.block<3, 3>(3 * a, 3 * b) = t.CalibrationCrossCovariance(a, b);
  }
  py::list measured;
  if (!lengths.is_none()) {
    for (const py::handle& pair : lengths) {
      const py::sequence s = py::reinterpret_borrow<py::sequence>(pair);
      if (!py::isinstance<py::sequence>(pair) || s.size() != 2) throw py::type_error("lengths: expected (a, b) pairs of point names");
      const MeasuredLength l = Take(LengthBetween(t, StringArg(s[0], "lengths"), StringArg(s[1], "lengths")));
      py::dict d;
      d["a"] = l.a, d["b"] = l.b, d["length_mm"] = l.length_mm, d["sigma_mm"] = l.Sigma();
      d["sigma_calibration_mm"] = l.calibration_sigma_mm, d["sigma_observation_mm"] = l.observation_sigma_mm;
      d["k"] = kLengthCoverageFactor, d["expanded_uncertainty_mm"] = kLengthCoverageFactor * l.Sigma();
      measured.append(d);
    }
  }
  py::dict out;
  out["points"] = names;
  out["position_mm"] = position;
  out["covariance"] = total;
  out["calibration_covariance"] = calibration;
  out["observation_covariance"] = observation;
  out["calibration_cross_covariance"] = cross;
  out["observation_sigma_px"] = t.observation_sigma_px;
  out["lengths"] = measured;
  return out;
}

// The Rig's files and its pickle.
void AddRigOutputs(py::class_<RigResult>& cls) {
  cls.def("write", [](const RigResult& r, const py::object& path) {
        Check(WriteFilesAtomically({{StringArg(path, "path"), r.text}}));
      }, py::arg("path"), "Writes the rig file `p4pcal calibrate --camera ... --output` writes, atomically.")
      .def("write_opencv_stereo", [](const RigResult& r, const py::object& path) {
        Check(WriteFilesAtomically({{StringArg(path, "path"), Take(OpenCvStereoYaml(r.rig))}}));
      }, py::arg("path"), "Writes cv::stereoCalibrate's file (two cameras) with the extrinsics' covariance, atomically.")
      .def("write_kalibr", [](const RigResult& r, const py::object& path) {
        Check(WriteFilesAtomically({{StringArg(path, "path"), Take(KalibrRigCamchainYaml(r.rig))}}));
      }, py::arg("path"), "Writes Kalibr's camchain of every camera (T_cn_cnm1 in metres), atomically.")
      .def("write_basalt", [](const RigResult& r, const py::object& path) {
        Check(WriteFilesAtomically({{StringArg(path, "path"), Take(BasaltRigCalibrationJson(r.rig))}}));
      }, py::arg("path"), "Writes Basalt's calibration of every camera (T_imu_cam in metres), atomically.")
      // Pickled as its rig file (what load_rig reads back) and its verdict's headline and severity.
      .def(py::pickle([](const RigResult& r) {
                        return py::make_tuple(kRigStateVersion, r.text, r.verdict_headline, r.verdict_severity);
                      },
                      [](const py::tuple& state) {
                        if (state.size() != 4 || py::cast<int>(state[0]) != kRigStateVersion) {
                          throw py::type_error("a pickled Rig holds (" + std::to_string(kRigStateVersion) +
                                               ", rig file text, verdict headline, verdict severity)");
                        }
                        RigResult out;
                        out.text = py::cast<std::string>(state[1]);
                        out.rig = Take(ParseRigFile(out.text, "pickled Rig"));
                        out.verdict_headline = py::cast<std::string>(state[2]);
                        out.verdict_severity = py::cast<std::string>(state[3]);
                        return out;
                      }));
}

// The design's rig (or `rig`, a calibrated Rig, instead) at its working points (rig_budget.h).
RigBudgetInput RigInputArg(const Design& design, const py::object& rig) {
  if (!rig.is_none() && !py::isinstance<RigResult>(rig)) throw py::type_error("rig: expected a p4pcal.Rig or None");
  return Take(RigBudgetInputOf(design.design, rig.is_none() ? nullptr : &rig.cast<const RigResult&>().rig));
}

py::dict RigBudgetBinding(const Design& design, const py::object& rig) {
  const RigBudgetInput in = RigInputArg(design, rig);
  const std::vector<RigPointBudget> budget = Take(ComputeRigBudget(in.rig, in.points_mm, in.image_noise_px));
  const int n = static_cast<int>(budget.size());
  py::array_t<double> points({n, 3});
  py::dict out;
  for (const char* source : {"total", "image_noise", "intrinsics", "extrinsics"}) out[source] = py::array_t<double>({n, 3, 3});
  for (int i = 0; i < n; ++i) {
    const RigPointBudget& b = budget[i];
    for (int r = 0; r < 3; ++r) points.mutable_at(i, r) = b.point_mm(r);
    const std::pair<const char*, Eigen::Matrix3d> parts[] = {
        {"total", b.Total()}, {"image_noise", b.image_noise}, {"intrinsics", b.intrinsics}, {"extrinsics", b.extrinsics}};
    for (const auto& [source, covariance] : parts) {
      py::array_t<double> a = out[source].cast<py::array_t<double>>();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) a.mutable_at(i, r, c) = covariance(r, c);
      }
    }
  }
  out["point_mm"] = points;
  out["image_noise_px"] = in.image_noise_px;
  return out;
}

py::dict RigSimulateBinding(const Design& design, const py::object& rig, int trials, int seed, const py::object& threads) {
  const RigBudgetInput in = RigInputArg(design, rig);
  RigSimulationOptions options;
  options.trials = trials;
  options.seed = static_cast<uint64_t>(seed);
  const int workers = ThreadsArg(threads);
  const std::vector<RigPointSimulation> rows = Take(Interruptible::Run([&](const CancelFlag* cancel) {
    RigSimulationOptions o = options;
    o.run = {workers, nullptr, cancel};
    return SimulateRigBudget(in.rig, in.points_mm, in.image_noise_px, o);
  }));
  const int n = static_cast<int>(rows.size());
  py::array_t<double> points({n, 3}), predicted({n, 3}), rms({n, 3});
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < 3; ++r) {
      points.mutable_at(i, r) = rows[i].point_mm(r);
      predicted.mutable_at(i, r) = rows[i].predicted_sigma_mm(r);
      rms.mutable_at(i, r) = rows[i].rms_mm(r);
    }
  }
  py::dict out;
  out["point_mm"] = points;
  out["predicted_sigma_mm"] = predicted;
  out["rms_mm"] = rms;
  out["trials"] = trials;
  return out;
}

void BindRigClass(py::module_& m) {
  py::class_<RigResult> cls(m, "Rig", "Two or more cameras calibrated together: each camera's intrinsics and pose from the "
                                  "reference (the first), their joint covariance, the verdict.");
  cls
      .def_property_readonly("names", [](const RigResult& r) { return r.rig.names; }, "the cameras, the reference first")
      .def_property_readonly("rms_px", [](const RigResult& r) { return r.rig.rms_px; },
                             "RMS reprojection error per point over every camera, px")
      .def_property_readonly("pixel_sigma_px", [](const RigResult& r) { return r.rig.sigma_px; },
                             "the image noise the covariance is scaled by, px")
      .def_property_readonly("parameter_names", [](const RigResult& r) { return r.rig.parameter_names; },
                             "the joint covariance's parameters: each camera's free intrinsics, each pose but the "
                             "reference's (rx ry rz rad, tx ty tz mm), the warp")
      .def_property_readonly("covariance", [](const RigResult& r) { return r.rig.covariance; },
                             "the joint covariance in parameter_names order (rad, mm, px)")
      .def_property_readonly("conditional", [](const RigResult& r) { return r.rig.conditional; },
                             "True: the intrinsics were held exactly and the sigmas ignore their uncertainty")
      .def_property_readonly("note", [](const RigResult& r) { return r.rig.note; }, "why the sigmas are conditional, or empty")
      .def_readonly("verdict_headline", &RigResult::verdict_headline, "the verdict in one line (empty for a loaded rig)")
      .def_readonly("verdict_severity", &RigResult::verdict_severity, "ok, warning or failure (empty for a loaded rig)")
      .def("camera", [](const RigResult& r, const py::object& name) {
        const int c = r.Index(name);
        return Camera{Take(ParseCameraFileWithCalibration(Take(RigCameraText(r.text, "rig", r.rig.names[c])), r.rig.names[c]))};
      }, py::arg("name"), "The camera `name` as its camera file has it (its intrinsics' covariance the joint one's block).")
      .def("camera_from_reference", [](const RigResult& r, const py::object& name) {
        const Pose& p = r.rig.camera_from_reference[r.Index(name)];
        return std::make_pair(Eigen::Matrix3d(p.rotation), Eigen::Vector3d(p.translation_mm));
      }, py::arg("name"), "(R, t_mm): x_camera = R x_reference + t, t in the target's units (mm)")
      .def("pose_covariance", [](const RigResult& r, const py::object& name) { return r.rig.PoseCovariance(r.Index(name)); },
           py::arg("name"), "the 6 x 6 covariance of camera_from_reference: rotation vector (rad), then translation (mm)")
      .def("rotation_determined", [](const RigResult& r, const py::object& name) { return !r.rig.RotationAbsorbedByLens(r.Index(name)); },
           py::arg("name"),
           "False when the camera or the reference has a splined lens whose knots were estimated: the lens absorbs a "
           "rotation of its camera, so its rotation (and t = -R C) and their sigmas are not a result (its centre, the "
           "baseline and triangulated points and lengths are)")
      .def("baseline_mm", [](const RigResult& r, const py::object& name) {
        const int c = r.Index(name);
        return std::make_pair(r.rig.Baseline(c), r.rig.BaselineStdDev(c));
      }, py::arg("name"), "(length, sigma) of the distance between the camera's optical centre and the reference's, mm")
      .def("__repr__", [](const RigResult& r) {
        std::string names;
        for (const std::string& n : r.rig.names) names += (names.empty() ? "" : ",") + n;
        return "<p4pcal.Rig " + names + " rms_px=" + FormatNumber(r.rig.rms_px, 4) + ">";
      });
  AddRigOutputs(cls);
}

}  // namespace

void BindRig(py::module_& m) {
  BindRigClass(m);
  m.def("calibrate_rig", &CalibrateRigBinding, py::arg("target"), py::arg("cameras"), py::kw_only(),
        py::arg("corners") = py::none(), py::arg("image_size") = py::none(), py::arg("models") = py::none(),
        py::arg("priors") = py::none(),
        py::arg("hold_intrinsics") = false, py::arg("options") = py::none(), py::arg("verdict") = py::none(),
        py::arg("threads") = 0, py::arg("detector") = "auto",
        "`p4pcal calibrate --camera`: cameras a dict name -> glob with one * (the frame: left07.jpg and right07.jpg are "
        "frame 07), the reference first; corners: one corners file for every camera, with image_size (width, height) "
        "px; models: name -> model for that camera (the others options' model); priors: name -> Camera (or a camera file's path) carrying its intrinsics' covariance; hold_intrinsics: "
        "the sigmas then conditional. options, verdict and keywords as calibrate's, for every camera.");
  m.def("rig_budget", &RigBudgetBinding, py::arg("design"), py::kw_only(), py::arg("rig") = py::none(),
        "`p4pcal budget`'s point budget of a design with a rig: section (or of `rig`, a calibrated Rig, at the design's "
        "working points): a dict of point_mm (n x 3, the reference camera's frame) and the 3 x 3 covariances (mm^2) "
        "total, image_noise (one measurement), intrinsics and extrinsics (the calibration's), n x 3 x 3 each.");
  m.def("rig_simulate", &RigSimulateBinding, py::arg("design"), py::kw_only(), py::arg("rig") = py::none(),
        py::arg("trials") = 10000, py::arg("seed") = 1, py::arg("threads") = 0,
        "Monte Carlo of rig_budget: per trial one calibration error from the covariance and one set of noisy pixels; "
        "a dict of point_mm, predicted_sigma_mm and rms_mm (n x 3) and trials. The same seed, the same numbers at any "
        "thread count.");
  m.def("load_rig", &LoadRig, py::arg("path"), "load_rig(path) -> Rig: a rig file as `p4pcal calibrate --camera` writes it.");
  m.def("triangulate", &TriangulateBinding, py::arg("rig"), py::arg("pixels"), py::kw_only(),
        py::arg("observation_sigma_px") = py::none(), py::arg("lengths") = py::none(),
        "`p4pcal triangulate`: pixels a CSV path (point,camera,x_px,y_px) or rows (point, camera, x_px, y_px); "
        "observation_sigma_px None: the rig's; lengths: (a, b) pairs. A dict: points, position_mm (n x 3, the "
        "reference camera's frame), covariance, calibration_covariance, observation_covariance (n x 3 x 3, mm^2), "
        "calibration_cross_covariance (3n x 3n, mm^2), observation_sigma_px, lengths (dicts with sigma_mm, its "
        "parts and expanded_uncertainty_mm = k sigma, k = 2).");
}

}  // namespace p4pcal::python
