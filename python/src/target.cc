// SPDX-License-Identifier: Apache-2.0
// p4pcal.Target, target.
#include "binding.h"
#include "p4pcal/formats/target_spec.h"

namespace p4pcal::python {

void BindTarget(py::module_& m) {
  py::class_<Target>(m, "Target", "A planar target: numbered points in its Z = 0 plane, mm.")
      .def(py::init([](const py::object& spec) { return TargetFromSpec(StringArg(spec, "spec")); }),
           py::arg("spec"), "Target(spec): as p4pcal.target(spec); a spec string is taken wherever a Target is")
      .def_property_readonly("points_mm", [](const Target& t) {
        Eigen::MatrixXd p = Eigen::MatrixXd::Zero(t.target.size(), 3);
        for (int i = 0; i < t.target.size(); ++i) p.row(i).head<2>() = t.target.points_mm[i].transpose();
        return p;
      }, "n x 3 target points (X, Y, 0), mm, in target order")
      .def_property_readonly("type", [](const Target& t) { return TargetTypeName(t.target.type); },
                             "the target family: checkerboard, circles, acircles, square, charuco, aprilgrid or points")
      .def_property_readonly("spacing_mm", [](const Target& t) { return t.target.spacing_mm; },
                             "grid spacing (the square's side), mm")
      .def("to_dict", [](const Target& t) {
        py::dict d;
        d["type"] = TargetTypeName(t.target.type);
        d["description"] = t.target.Describe();
        d["spacing_mm"] = t.target.spacing_mm;
        Eigen::MatrixXd p(t.target.size(), 2);
        for (int i = 0; i < t.target.size(); ++i) p.row(i) = t.target.points_mm[i].transpose();
        d["points_mm"] = p;
        return d;
      }, "type, description, spacing_mm, points_mm (n x 2, mm)")
      .def("__len__", [](const Target& t) { return t.target.size(); })
      // Pickled as its spec and, for a target file, the file's text as it was parsed (Dask and
      // multiprocessing send targets so): a worker in another folder, or after the file changed,
      // unpickles the same target.
      .def(py::pickle(
          [](const Target& t) {
            if (t.spec.empty()) throw py::type_error("a design's target cannot be pickled: pickle p4pcal.target(spec)");
            return py::make_tuple(t.spec, t.file_text);
          },
          [](const py::tuple& state) {
            if (state.size() != 2) throw py::type_error("a pickled Target holds (spec, file text)");
            return TargetFromState(StringArg(state[0], "spec"), StringArg(state[1], "file text"));
          }))
      .def("__repr__", [](const Target& t) { return "<p4pcal.Target " + t.target.Describe() + ">"; });
  m.def("target", [](const py::object& spec) { return TargetFromSpec(StringArg(spec, "spec")); },
        py::arg("spec"),
        "target(spec) -> Target: checkerboard:COLSxROWS:PITCH_MM (inner corners), circles:COLSxROWS:PITCH_MM, "
        "acircles:COLSxROWS:PITCH_MM, square:SIDE_MM[:MARKER_DIAMETER_MM], charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT"
        "[:legacy], aprilgrid:COLSxROWS:TAG_MM:SPACING_RATIO, a YAML target file (lengths in mm; docs/config.md) "
        "or a Kalibr target YAML.");
}

}  // namespace p4pcal::python
