// SPDX-License-Identifier: Apache-2.0
// A target comparison (analysis/target_comparison.h) as a Markdown report and an SVG plot.
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/target_comparison.h"

namespace p4pcal {

// The report: what was compared, per group a table of predicted and Monte Carlo sigmas (deg),
// the slopes of log sigma against log n, and what they mean. `design_name` names the design in
// the text (e.g. its file), `generated_by` the command that regenerates the report, both plain
// text written as code spans (whatever they hold: a backtick, HTML), `plot_file` (may be empty)
// the SVG it links.
std::string TargetComparisonMarkdown(const TargetComparison& comparison, const std::string& design_name,
                                     const std::string& generated_by, const std::string& plot_file);
// Sigma (deg) of azimuth, pitch and roll against n on log-log axes (ticks at the design's n):
// refined covariance (thick lines), paper budget (thin), refined Monte Carlo (dots); the title
// names `design_name`.
std::string TargetComparisonSvg(const TargetComparison& comparison, const std::string& design_name);

}  // namespace p4pcal
