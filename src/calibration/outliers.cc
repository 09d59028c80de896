// SPDX-License-Identifier: Apache-2.0
// Outlier passes of a calibration: points beyond K sigma leave the solve.
#include "calibration/calibrate_internal.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <set>
#include <string>
#include <thread>
#include <vector>


#include "p4pcal/base/io.h"
#include "p4pcal/calibration/calibrate.h"

namespace p4pcal::internal {

// Outlier passes: points beyond K sigma leave the solve (listed per view), which is re-solved,
// until none is left or the passes run out. A view left with fewer than 4 points leaves too.
Status RejectOutliers(const CalibrateOptions& options, int n_global, Problem* problem, Calibration* result,
                      const std::function<Status()>& solve) {
  auto dof = [&] { return 2 * problem->NumPoints() - n_global - kPose * static_cast<int>(problem->points.size()); };
    for (int pass = 0; pass < options.max_outlier_passes; ++pass) {
      const std::vector<std::vector<double>> norms = ResidualNorms(*problem);
      if (dof() <= 0) break;
      const double sigma = options.pixel_sigma_px > 0 ? 1.0 : std::sqrt(SquaredSum(norms) / dof());
      // With a given sigma the whitened residuals are in px: compare with K * sigma px.
      const double limit = options.outlier_sigma * (options.pixel_sigma_px > 0 ? options.pixel_sigma_px : sigma);
      int dropped = 0;
      for (size_t v = 0; v < problem->points.size(); ++v) {
        ViewPoints& p = problem->points[v];
        ViewPoints kept;
        for (int i = 0; i < p.size(); ++i) {
          if (norms[v][i] > limit) {
            result->views[problem->view[v]].outliers.push_back(p.index[i]);
            ++dropped;
            continue;
          }
          kept.index.push_back(p.index[i]);
          kept.xy_mm.push_back(p.xy_mm[i]);
          kept.warp_basis.push_back(p.warp_basis[i]);
          kept.pixels_px.push_back(p.pixels_px[i]);
          kept.inverse_sigma.push_back(p.inverse_sigma[i]);
        }
        p = std::move(kept);
      }
      // A view left with fewer than 4 points no longer fixes its pose: it leaves the solve.
      for (size_t v = problem->points.size(); v-- > 0;) {
        if (problem->points[v].size() >= 4) continue;
        CalibratedView& out = result->views[problem->view[v]];
        out.used = false;
        out.message = "fewer than 4 points left after outlier rejection";
        problem->points.erase(problem->points.begin() + v);
        problem->poses.erase(problem->poses.begin() + v);
        problem->view.erase(problem->view.begin() + v);
      }
      if (problem->points.size() < 3) return Status::Error("fewer than 3 views left after outlier rejection");
      result->n_outliers += dropped;
      if (dropped == 0) break;
      if (Status s = solve(); !s.ok()) return s;
    }
  return Status::Ok();
}

}  // namespace p4pcal::internal
