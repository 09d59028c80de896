// SPDX-License-Identifier: Apache-2.0
// `import p4pcal`: the compiled module p4pcal._p4pcal, which the package's __init__.py
// re-exports. One file per concept a user names (binding.h).
#include "binding.h"
#include "p4pcal/base/version.h"
#include "p4pcal/vision/detect.h"
#include "tables.h"

PYBIND11_MODULE(_p4pcal, m) {
  using namespace p4pcal;
  using namespace p4pcal::python;
  m.doc() =
      "p4pcal: camera attitude and intrinsic calibration from planar targets, with the uncertainty of every "
      "result.\n\nAngles in degrees and lengths in mm at this interface; pose quantities and covariances in the "
      "order (azimuth, pitch, roll, tx, ty, tz) of docs/conventions.md.";
  m.attr("__version__") = Version();
  // The tool's caps: OpenCV's decoded-image ceiling as the CLI sets it (detect.h); it takes effect
  // unless OpenCV decoded an image in this process before (cv2.imread before import p4pcal).
  LimitOpenCvImageSize();
  BindErrors(m);
  BindCamera(m);
  BindTarget(m);
  BindPose(m);
  BindDetection(m);
  BindCalibration(m);
  BindNextView(m);
  BindDesign(m);
  BindRig(m);
  m.def("columns", [](const py::sequence& rows) { return Columns(rows); }, py::arg("rows"),
        "A dict of numpy columns from a list of p4pcal results (Pose, BudgetRow, SimulationRow, CalibrationView, "
        "Finding: anything with to_dict()), which pandas.DataFrame takes: numbers as float64 (NaN where empty), "
        "integers as int64, booleans as bool, text as object arrays.");
}
