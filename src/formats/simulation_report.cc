#include "p4pcal/formats/simulation_report.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "p4pcal/base/io.h"

namespace p4pcal {

std::string SimulationCsv(const std::vector<SimulationRow>& rows, NoiseModel model) {
  static const char* kNames[6] = {"azimuth", "pitch", "roll", "tx", "ty", "tz"};
  std::ostringstream out;
  out << kSimulationCsvHeader << "\n";
  for (const SimulationRow& r : rows) {
    const Vector6d rms = r.McRms();
    for (int q = 0; q < 6; ++q) {
      const double f = q < 3 ? DegFromRad(1.0) : 1.0;
      out << EstimatorName(r.estimator) << ',' << r.n_points << ','
          << FormatNumber(DegFromRad(r.attitude.azimuth_rad), 12) << ','
          << FormatNumber(DegFromRad(r.attitude.pitch_rad), 12) << ','
          << FormatNumber(DegFromRad(r.attitude.roll_rad), 12) << ',' << kNames[q] << ','
          << BudgetSourceName(r.source) << ',' << NoiseModelName(model) << ',' << r.trials << ','
          << FormatNumber(f * r.predicted(q)) << ',' << FormatNumber(f * r.mean(q)) << ','
          << FormatNumber(f * r.std_dev(q)) << ',' << FormatNumber(f * r.max_abs(q)) << ','
          << (q < 3 ? "deg" : "mm") << ',' << FormatNumber(f * rms(q)) << ','
          << (std::isfinite(r.mc_rms_over_predicted(q)) ? FormatNumber(r.mc_rms_over_predicted(q)) : std::string()) << ','
          << FormatNumber(f * r.predicted_bias(q)) << "\n";
    }
  }
  return out.str();
}

}  // namespace p4pcal
