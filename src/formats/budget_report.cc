// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/formats/budget_report.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "p4pcal/analysis/visibility.h"
#include "p4pcal/base/io.h"
#include "formats/row_key.h"

namespace p4pcal {
namespace {

constexpr const char* kQuantityNames[6] = {"azimuth", "pitch", "roll", "tx", "ty", "tz"};

bool IsAngle(int quantity) { return quantity < 3; }
const char* Unit(int quantity) { return IsAngle(quantity) ? "deg" : "mm"; }
double ToOutput(int quantity, double value) {
  return IsAngle(quantity) ? DegFromRad(value) : value;
}

// A nominal angle in degrees to 12 significant digits (hides the last-bit rounding of the
// degree -> radian -> rotation -> radian -> degree round trip).
Number AngleDeg(double rad) { return Number{DegFromRad(rad), 12}; }
double Rounded(const Number& n) { return std::stod(FormatNumber(n.value, n.digits)); }

std::string Fixed(double value, int decimals) {
  char buffer[64];
  // No "-0.00000": a value that rounds to zero prints as zero.
  if (std::abs(value) < 0.5 * std::pow(10.0, -decimals)) value = 0.0;
  std::snprintf(buffer, sizeof(buffer), "%10.*f", decimals, value);
  return buffer;
}

}  // namespace

std::vector<TableColumn> BudgetColumns() {
  std::vector<const char*> help = internal::AttitudeRowKeyHelp();
  help.insert(help.end(), {"the source's first-order 1-sigma effect on the quantity, in `unit`",
                           "its worst case (every error at its bound with the worst sign), in `unit`", "deg or mm"});
  return DocumentedColumns(kBudgetCsvHeader, help);
}

Table BudgetCells(const std::vector<Budget>& budgets) {
  Table table{ColumnsOfHeader(kBudgetCsvHeader), {}};
  for (const Budget& budget : budgets) {
    const Attitude& a = budget.nominal_attitude;
    for (int q = 0; q < 6; ++q) {
      for (const BudgetTerm& term : budget.terms) {
        table.rows.push_back({std::string(EstimatorName(budget.estimator)), static_cast<long long>(budget.n_points),
                              AngleDeg(a.azimuth_rad), AngleDeg(a.pitch_rad), AngleDeg(a.roll_rad),
                              std::string(kQuantityNames[q]), std::string(BudgetSourceName(term.source)),
                              Number{ToOutput(q, term.first_order(q))}, Number{ToOutput(q, term.worst_case(q))},
                              std::string(Unit(q))});
      }
    }
  }
  return table;
}

std::string BudgetCsv(const std::vector<Budget>& budgets) { return CsvText(BudgetCells(budgets)); }

std::string BudgetYaml(const std::vector<Budget>& budgets) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("p4pcal first-order error budget; angles in deg, translations in mm");
  out << YAML::BeginMap << YAML::Key << "budgets" << YAML::Value << YAML::BeginSeq;
  for (const Budget& budget : budgets) {
    const Attitude& a = budget.nominal_attitude;
    const Eigen::Vector3d& t = budget.nominal_translation_mm;
    out << YAML::BeginMap;
    out << YAML::Key << "estimator" << YAML::Value << EstimatorName(budget.estimator);
    out << YAML::Key << "n_points" << YAML::Value << budget.n_points;
    if (budget.n_points < budget.target_points) {
      out << YAML::Key << "target_points" << YAML::Value << budget.target_points;
      out << YAML::Key << "point_ids" << YAML::Value << FormatPointIds(budget.point_ids);
    }
    out << YAML::Key << "attitude_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << Rounded(AngleDeg(a.azimuth_rad)) << Rounded(AngleDeg(a.pitch_rad)) << Rounded(AngleDeg(a.roll_rad))
        << YAML::EndSeq;
    out << YAML::Key << "translation_mm" << YAML::Value << YAML::Flow << YAML::BeginSeq << t(0) << t(1) << t(2)
        << YAML::EndSeq;
    out << YAML::Key << "sources" << YAML::Value << YAML::BeginMap;
    for (const BudgetTerm& term : budget.terms) {
      out << YAML::Key << BudgetSourceName(term.source) << YAML::Value << YAML::BeginMap;
      for (const char* kind : {"first_order", "worst_case"}) {
        const Vector6d& v = std::string(kind) == "first_order" ? term.first_order : term.worst_case;
        out << YAML::Key << kind << YAML::Value << YAML::Flow << YAML::BeginMap;
        for (int q = 0; q < 6; ++q) {
          out << YAML::Key << std::string(kQuantityNames[q]) + "_" + Unit(q) << YAML::Value << ToOutput(q, v(q));
        }
        out << YAML::EndMap;
      }
      out << YAML::EndMap;
    }
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string BudgetTable(const std::vector<Budget>& budgets) {
  // Group by (estimator, points seen) in order of first appearance.
  std::vector<std::vector<const Budget*>> groups;
  std::map<std::pair<int, std::vector<int>>, size_t> index;
  for (const Budget& b : budgets) {
    const auto key = std::make_pair(static_cast<int>(b.estimator), b.point_ids);
    auto [it, inserted] = index.emplace(key, groups.size());
    if (inserted) groups.emplace_back();
    groups[it->second].push_back(&b);
  }
  std::ostringstream out;
  for (const auto& group : groups) {
    const Budget& first = *group.front();
    for (int q = 0; q < 6; ++q) {
      const int decimals = IsAngle(q) ? 5 : 4;
      out << EstimatorName(first.estimator) << ", " << first.n_points << " points";
      if (first.n_points < first.target_points) {
        out << " of " << first.target_points << " seen (ids " << FormatPointIds(first.point_ids) << ")";
      }
      out << ": error in " << kQuantityNames[q] << " (" << Unit(q) << ")\n";
      const char* angle_rows[3] = {"A_Z (deg)", "A_X (deg)", "A_Y (deg)"};
      for (int r = 0; r < 3; ++r) {
        char label[32];
        std::snprintf(label, sizeof(label), "  %-20s", angle_rows[r]);
        out << label;
        for (const Budget* b : group) {
          out << Fixed(DegFromRad(b->nominal_attitude.Vector()(r)), 1);
        }
        out << "\n";
      }
      for (const BudgetTerm& term : first.terms) {
        char label[32];
        std::snprintf(label, sizeof(label), "  %-20s", BudgetSourceName(term.source));
        out << label;
        for (const Budget* b : group) {
          out << Fixed(ToOutput(q, b->term(term.source).first_order(q)), decimals);
        }
        out << "\n";
      }
      // The worst case sums every coordinate's term with an adverse sign: the seed's bound for its
      // 4 points (8 coordinates); for a grid (a 54-point board's 108) a bound no error reaches.
      if (first.n_points <= 4) {
        out << "  total, worst case   ";
        for (const Budget* b : group) {
          out << Fixed(ToOutput(q, b->term(BudgetSource::kTotal).worst_case(q)), decimals);
        }
        out << "\n";
      }
      out << "\n";
    }
  }
  out << "first order: root-sum-square for random sources (image_noise, target_points), signed\n"
         "sum for systematic ones; total = root-sum-square of the five (seed eq. 22). Worst\n"
         "case (4-point targets; the CSV has it for every target): every term's sign adverse, summed.\n";
  return out.str();
}

}  // namespace p4pcal
