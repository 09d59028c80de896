// SPDX-License-Identifier: Apache-2.0
// The calibration report's board-poses figure (calibration_figures.h).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "p4pcal/base/pose.h"
#include "p4pcal/base/target.h"
#include "p4pcal/calibration/calibrate.h"
#include "formats/calibration_figures.h"
#include "formats/svg_plot.h"

namespace p4pcal::internal {

namespace {

// One orthographic panel of the board poses: camera coordinates (mm) `a` across and `b` down
// (0 x, 1 y, 2 z), each used board's outline and number, and the camera's field of view.
std::string PosesPanel(const Calibration& c, const std::vector<std::vector<Eigen::Vector3d>>& outlines, int a, int b,
                       bool b_down, const std::string& title, const std::string& a_label, const std::string& b_label) {
  static const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                   "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  for (const auto& o : outlines) {
    for (const Eigen::Vector3d& p : o) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  // One scale on both axes (a square range about the boards and the camera).
  const double span = 1.16 * std::max(hi(a) - lo(a), hi(b) - lo(b)) + 1e-9;
  const double ca = 0.5 * (lo(a) + hi(a)), cb = 0.5 * (lo(b) + hi(b));
  SvgFigure figure(400, 400, title);
  figure.SetRange(ca - span / 2, ca + span / 2, cb - span / 2, cb + span / 2, b_down);
  // The field of view (the image's edges through the pinhole model) to the farthest board or
  // the figure's edge, whichever is nearer.
  const int across = a == 2 ? b : a;
  const double half = across == 0 ? 0.5 * c.camera.width_px / c.camera.fx_px : 0.5 * c.camera.height_px / c.camera.fy_px;
  const double centre_across = across == a ? ca : cb;
  for (double side : {-1.0, 1.0}) {
    const double reach = std::min(hi(2), std::abs(centre_across + side * span / 2) / half);
    Eigen::Vector3d edge = Eigen::Vector3d::Zero();
    edge(2) = reach;
    edge(across) = side * half * reach;
    figure.Line(0, 0, edge(a), edge(b), "#999", 1);
  }
  figure.Dot(0, 0, 3, "#222");
  int used = 0;
  for (size_t v = 0, k = 0; v < c.views.size(); ++v) {
    if (!c.views[v].used) continue;
    const std::vector<Eigen::Vector3d>& o = outlines[k++];
    std::vector<Eigen::Vector2d> line;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < o.size(); ++i) {
      line.emplace_back(o[i](a), o[i](b));
      if (i + 1 < o.size()) centre += o[i] / (o.size() - 1);
    }
    figure.Polyline(line, kColours[used++ % 10], 1.5);
    figure.Text(centre(a), centre(b), std::to_string(v + 1), "middle", 9);
  }
  figure.Axes(a_label, b_label);
  figure.Legend({{{"#999", "field of view", "line"}}, {{"#222", "camera", "dot"}}});
  return figure.Finish();
}

}  // namespace

std::string BoardPosesFigure(const Calibration& c, const PlanarTarget& target) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
  for (const Eigen::Vector2d& p : target.points_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const std::vector<Eigen::Vector2d> corners = {{lo(0), lo(1)}, {hi(0), lo(1)}, {hi(0), hi(1)}, {lo(0), hi(1)}, {lo(0), lo(1)}};
  std::vector<std::vector<Eigen::Vector3d>> outlines;
  for (const CalibratedView& view : c.views) {
    if (!view.used) continue;
    std::vector<Eigen::Vector3d> o;
    for (const Eigen::Vector2d& q : corners) o.push_back(view.camera_from_target.Apply(Eigen::Vector3d(q(0), q(1), 0)));
    outlines.push_back(o);
  }
  return ComposePanels({PosesPanel(c, outlines, 0, 2, false, "Board poses from above (numbers: the views)", "x (mm)", "z (mm)"),
                        PosesPanel(c, outlines, 2, 1, true, "Board poses from the side", "z (mm)", "y (mm)")}, 2);
}

}  // namespace p4pcal::internal
