// SPDX-License-Identifier: Apache-2.0
// p4pcal design: the cheapest design that meets a requirement (analysis/design_search.h), its
// varied design files (formats/design_file.h) and the command.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "p4pcal/analysis/design_search.h"
#include "p4pcal/analysis/rig_budget.h"
#include "p4pcal/base/attitude.h"
#include "p4pcal/base/io.h"
#include "p4pcal/formats/design_file.h"
#include "test_cli.h"

namespace p4pcal {
namespace {

using testing::P4pcal;
using testing::RunResult;
using testing::TempDir;

// Independent Monte Carlo of a design (a seed the search did not use), all sources together.
std::vector<SimulationRow> MonteCarlo(const SystemDesign& design, int trials) {
  SimulateOptions options;
  options.trials = trials;
  options.seed = 20261220;
  options.run.threads = 2;
  options.sources = {BudgetSource::kTotal};
  return Simulate(design, options).value();
}

// Every row's RMS error within the requirement, allowing three standard errors of an RMS of the
// row's trials (its relative standard error is 1 / sqrt(2 n) for a near-normal error).
void ExpectMonteCarloMeets(const std::vector<SimulationRow>& rows, const PoseRequirement& requirement) {
  for (const SimulationRow& row : rows) {
    const double slack = row.trials > 1 ? 3.0 / std::sqrt(2.0 * row.trials) : 0.0;
    for (int q = 0; q < 6; ++q) {
      EXPECT_LE(row.McRms()(q), requirement.max_sigma(q) * (1 + slack))
          << PoseQuantityName(q) << " at azimuth " << DegFromRad(row.attitude.azimuth_rad);
    }
  }
}

// Each design one step cheaper in one varied quantity (within its range) fails the budget.
void ExpectCheaperNeighboursFail(const DesignBuilder& build, const DesignSearchOptions& options,
                                 const std::vector<double>& values) {
  for (size_t i = 0; i < options.vary.size(); ++i) {
    std::vector<double> neighbour = values;
    neighbour[i] -= options.vary[i].step;
    if (neighbour[i] < options.vary[i].min) continue;
    StatusOr<SystemDesign> design = build(neighbour);
    if (!design.ok()) continue;  // outside what the file allows: not a design
    const Vector6d worst = WorstTotal(ComputeDesignBudgets(*design).value());
    EXPECT_FALSE((worst.array() <= options.requirement.max_sigma.array()).all())
        << options.vary[i].key << " = " << neighbour[i] << " also meets the requirement";
  }
}

TEST(DesignVariable, ValuesEndAtMaxAndErrorsNameTheKey) {
  const DesignVariable side = DesignVariable::Parse("target.side_mm=100:1000:10").value();
  EXPECT_EQ(side.key, "target.side_mm");
  EXPECT_EQ(side.count(), 91);
  EXPECT_EQ(side.value(0), 100);
  EXPECT_EQ(side.value(35), 450);
  EXPECT_EQ(side.value(90), 1000);
  const DesignVariable uneven = DesignVariable::Parse("d=0:5:2").value();
  ASSERT_EQ(uneven.count(), 4);  // 0 2 4 5: max is always a value
  EXPECT_EQ(uneven.value(2), 4);
  EXPECT_EQ(uneven.value(3), 5);
  // A step that does not add up exactly in binary still ends on max, without a near-duplicate.
  const DesignVariable tenths = DesignVariable::Parse("e=0.1:0.7:0.1").value();
  EXPECT_EQ(tenths.count(), 7);
  EXPECT_EQ(DesignVariable::Parse("x=3:3").value().count(), 1);
  EXPECT_EQ(DesignVariable::ParseList("a=1:2:1,b=3:4").value().size(), 2u);
  for (const char* bad : {"target.side_mm", "=1:2", "k=1", "k=1:2:3:4", "k=a:2", "k=5:1", "k=1:2:-1", "k=1:inf"}) {
    EXPECT_FALSE(DesignVariable::Parse(bad).ok()) << bad;
  }
  EXPECT_NE(DesignVariable::Parse("k=5:1").status().message().find("k:"), std::string::npos);
  EXPECT_NE(DesignVariable::ParseList("a=1:2,a=3:4").status().message().find("varied twice"), std::string::npos);
}

// Issue 30: "--vary target.side_mm=100:1000" (no step) evaluated 100 and 1000 alone, so the seed's
// own requirement, which 450 mm meets, found nothing. Without a step: 100 intervals, integers for
// the integer keys.
TEST(DesignVariable, NoStepIsAGridNotTheTwoEnds) {
  const DesignVariable side = DesignVariable::Parse("target.side_mm=100:1000").value();
  ASSERT_EQ(side.count(), kDefaultDesignIntervals + 1);
  EXPECT_DOUBLE_EQ(side.value(1), 109);
  EXPECT_DOUBLE_EQ(side.value(39), 451);
  EXPECT_EQ(side.value(100), 1000);
  const DesignVariable cols = DesignVariable::Parse("target.cols=3:12").value();
  ASSERT_EQ(cols.count(), 10);  // 3, 4, ..., 12
  for (int i = 0; i < cols.count(); ++i) EXPECT_EQ(cols.value(i), 3 + i);
  const DesignVariable wide = DesignVariable::Parse("camera.resolution_px[0]=640:4096").value();
  EXPECT_EQ(wide.step, 35);  // ceil(3456 / 100): whole pixels
  for (int i = 0; i < wide.count(); ++i) EXPECT_EQ(wide.value(i), std::round(wide.value(i))) << i;
  EXPECT_EQ(DesignVariable::Parse("target.side_mm=450:450").value().count(), 1);
}

TEST(CliDesign, NoStepFindsWhatTheStepFinds) {
  const std::string design = "design --required-sigma 0.05,0.2,0.2 --trials 2000 --vary target.side_mm=100:1000";
  const RunResult stepped = P4pcal(design + ":9");
  const RunResult unstepped = P4pcal(design);
  ASSERT_EQ(stepped.exit_code, 0) << stepped.output;
  EXPECT_EQ(unstepped.exit_code, 0) << unstepped.output;
  EXPECT_EQ(unstepped.output, stepped.output);
}

TEST(DesignFile, SetValuesChangesOnlyTheKeysNamed) {
  const std::string text = SeedDesignYaml();
  const std::string varied =
      SetDesignValues(text, "seed", {"target.side_mm", "nominal.translation_mm[2]", "errors.image_noise_px"},
                      {300, 2500, 0.25})
          .value();
  const SystemDesign d = ParseSystemDesign(varied, "varied").value();
  const SystemDesign seed = SeedDesign();
  EXPECT_DOUBLE_EQ(d.target.spacing_mm, 300);
  EXPECT_DOUBLE_EQ(d.translation_mm.z(), 2500);
  EXPECT_DOUBLE_EQ(d.errors.image_noise_px, 0.25);
  EXPECT_DOUBLE_EQ(d.translation_mm.x(), seed.translation_mm.x());
  EXPECT_EQ(d.attitudes.size(), seed.attitudes.size());
  EXPECT_DOUBLE_EQ(d.errors.principal_point_px.x(), seed.errors.principal_point_px.x());
  EXPECT_DOUBLE_EQ(d.camera.fx_px, seed.camera.fx_px);
  EXPECT_EQ(d.estimators, seed.estimators);
  // An integer value is written as one (a grid's cols must parse as an integer).
  const std::string grid = "camera: {focal_length_mm: 35, pixel_size_um: [5.5, 5.5], principal_point_px: [2048, 2048], resolution_px: [4096, 4096]}\n"
                           "target: {type: checkerboard, cols: 5, rows: 5, pitch_mm: 50}\n"
                           "nominal: {translation_mm: [0, 0, 2000], attitudes_deg: [[0, 0, 0]]}\n";
  const SystemDesign g =
      ParseSystemDesign(SetDesignValues(grid, "grid", {"target.cols"}, {7}).value(), "grid").value();
  EXPECT_EQ(g.target.cols, 7);
  // The errors name the source, the key and what is wrong.
  for (const char* key : {"target.sid_mm.x", "nominal.translation_mm[3]", "camera.focal_length_mm[0]", "target.[x]"}) {
    const Status s = SetDesignValues(text, "seed", {key}, {1}).status();
    EXPECT_FALSE(s.ok()) << key;
    EXPECT_NE(s.message().find(std::string("seed: vary: ") + key), std::string::npos) << s.message();
  }
  // A new key the parser does not know is its error, naming the varied value.
  const Status unknown = DesignTextBuilder(text, "seed", {"target.sid_mm"})({1}).status();
  EXPECT_NE(unknown.message().find("seed with target.sid_mm = 1"), std::string::npos) << unknown.message();
}

// The seed's own case: the 450 mm square at 2 m with the seed's error sizes. The requirement the
// seed's design just meets (its largest 1-sigma of each angle over the nine attitudes and both
// estimators, by the budget and by the search's own Monte Carlo) returns a design no larger.
TEST(DesignSearch, SeedRequirementReturnsNoLargerThanTheSeed) {
  const SystemDesign seed = SeedDesign();
  DesignSearchOptions options;
  options.vary = {DesignVariable::Parse("target.side_mm=100:1000:10").value()};
  const Vector6d budget = WorstTotal(ComputeDesignBudgets(seed).value());
  SimulateOptions simulate;
  simulate.trials = options.trials;
  simulate.seed = options.seed;
  simulate.sources = {BudgetSource::kTotal};
  Vector6d mc = Vector6d::Zero();
  for (const SimulationRow& row : Simulate(seed, simulate).value()) mc = mc.cwiseMax(row.McRms());
  for (int q = 0; q < 3; ++q) options.requirement.max_sigma(q) = std::max(budget(q), mc(q));
  const DesignBuilder build = DesignTextBuilder(SeedDesignYaml(), "seed", {"target.side_mm"});
  const DesignSearchResult r = SearchDesigns(build, options).value();
  ASSERT_TRUE(r.met);
  EXPECT_LE(r.chosen.values[0], 450);
  EXPECT_LE(r.design.target.spacing_mm, 450);
  // Squares beyond about 600 mm leave the image at some attitude (the seed's principal point is
  // at (1024.5, 1024.5) of 4096 x 4096): refused by the default visibility, and counted.
  EXPECT_EQ(r.evaluated + r.invalid, 91);
  EXPECT_GT(r.invalid, 0);
  EXPECT_EQ(r.first_invalid.rfind("target.side_mm = ", 0), 0u) << r.first_invalid;
  EXPECT_DOUBLE_EQ(r.chosen.cost, r.chosen.values[0]);  // the square's extent is its side
  ExpectMonteCarloMeets(MonteCarlo(r.design, 10000), options.requirement);
  ExpectCheaperNeighboursFail(build, options, r.chosen.values);
}

// A checkerboard whose points per side vary, cheapest in points, with image noise and target-point
// errors only: 0.006 deg in azimuth, 0.06 deg in pitch and roll (tilt is ten times less well
// determined than the rotation in the plane at these near-frontal poses).
TEST(DesignSearch, FewestCheckerboardPointsForARequirement) {
  const std::string base =
      "camera: {focal_length_mm: 35, pixel_size_um: [5.5, 5.5], principal_point_px: [2048, 2048], resolution_px: [4096, 4096]}\n"
      "target: {type: checkerboard, cols: 3, rows: 3, pitch_mm: 50}\n"
      "nominal: {translation_mm: [0, 0, 2000], attitudes_deg: [[0, 0, 0], [20, 5, 5], [-20, -5, 5]]}\n"
      "errors: {image_noise_px: 0.3, target_points_mm: 0.05}\n"
      "estimators: [refined]\n";
  DesignSearchOptions options;
  options.vary = DesignVariable::ParseList("target.cols=2:12:1,target.rows=2:12:1").value();
  options.cost = DesignCostSpec::Parse("target_points", options.vary).value();
  options.requirement = PoseRequirement::Parse("0.006,0.06,0.06").value();
  const DesignBuilder build = DesignTextBuilder(base, "grid", {"target.cols", "target.rows"});
  const DesignSearchResult r = SearchDesigns(build, options).value();
  ASSERT_TRUE(r.met);
  EXPECT_EQ(r.chosen.cost, r.design.target.size());
  EXPECT_GT(r.design.target.size(), 4);  // the requirement is beyond a 2 x 2 grid
  EXPECT_LT(r.design.target.size(), 144);  // and within the grid's range
  ExpectMonteCarloMeets(MonteCarlo(r.design, 10000), options.requirement);
  ExpectCheaperNeighboursFail(build, options, r.chosen.values);
}

// The square's side and the distance together, with a translation requirement: the smallest
// square wins, at whichever distance meets tz.
TEST(DesignSearch, SideAndDistanceWithATranslationRequirement) {
  DesignSearchOptions options;
  options.vary = DesignVariable::ParseList("target.side_mm=200:800:50,nominal.translation_mm[2]=1000:3000:500").value();
  options.requirement = PoseRequirement::Parse("0.2,0.2,0.2,5,5,15").value();
  const DesignBuilder build = DesignTextBuilder(SeedDesignYaml(), "seed", {"target.side_mm", "nominal.translation_mm[2]"});
  const DesignSearchResult r = SearchDesigns(build, options).value();
  ASSERT_TRUE(r.met);
  ExpectMonteCarloMeets(MonteCarlo(r.design, 10000), options.requirement);
  ExpectCheaperNeighboursFail(build, options, r.chosen.values);
  // The design just below in side fails at every distance: the search did not miss a cheaper one.
  for (int k = 0; k < options.vary[1].count(); ++k) {
    StatusOr<SystemDesign> smaller = build({r.chosen.values[0] - 50, options.vary[1].value(k)});
    if (!smaller.ok()) continue;
    const Vector6d worst = WorstTotal(ComputeDesignBudgets(*smaller).value());
    EXPECT_FALSE((worst.array() <= options.requirement.max_sigma.array()).all()) << options.vary[1].value(k);
  }
}

// Nothing on the grid meets it: the closest design and the requirement that binds.
TEST(DesignSearch, NothingMeetsItSaysWhatBinds) {
  DesignSearchOptions options;
  options.vary = {DesignVariable::Parse("target.side_mm=100:500:100").value()};
  options.requirement = PoseRequirement::Parse("1,0.001,1").value();
  const DesignSearchResult r =
      SearchDesigns(DesignTextBuilder(SeedDesignYaml(), "seed", {"target.side_mm"}), options).value();
  EXPECT_FALSE(r.met);
  EXPECT_EQ(r.meeting_budget, 0);
  EXPECT_EQ(r.chosen.values[0], 500);  // the largest square comes closest
  EXPECT_EQ(r.chosen.binding_quantity, 1);  // pitch
  EXPECT_GT(r.chosen.ratio(1), 1);
  EXPECT_NE(r.chosen.binding_where.find("deg"), std::string::npos);
  EXPECT_TRUE(r.monte_carlo.empty());
}

TEST(DesignSearch, OptionsAreValidated) {
  DesignSearchOptions options;
  const DesignBuilder build = DesignTextBuilder(SeedDesignYaml(), "seed", {"target.side_mm"});
  EXPECT_FALSE(SearchDesigns(build, options).ok());  // no requirement
  options.requirement = PoseRequirement::Parse("0.1,0.1,0.1").value();
  EXPECT_FALSE(SearchDesigns(build, options).ok());  // nothing varies
  options.vary = DesignVariable::ParseList("a=0:2000:1,b=0:2000:1").value();
  EXPECT_NE(options.Validate().message().find("more than"), std::string::npos);
  options.vary = {DesignVariable::Parse("target.side_mm=-10:-1:1").value()};
  const Status none = SearchDesigns(build, options).status();
  EXPECT_NE(none.message().find("no design of the grid could be built"), std::string::npos) << none.message();
  EXPECT_FALSE(DesignCostSpec::Parse("weight", options.vary).ok());
  EXPECT_EQ(DesignCostSpec::Parse("target.side_mm", options.vary).value().kind, DesignCost::kVariable);
}

TEST(CliDesign, WritesADesignBudgetReadsAndExitCodesSayWhetherItWasMet) {
  const auto dir = TempDir("design");
  const std::string out = (dir / "found.yaml").string();
  const RunResult r = P4pcal("design --required-sigma 0.022,0.165,0.165 --vary target.side_mm=200:800:10 --trials 2000 "
                             "--output " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("confirmed by Monte Carlo"), std::string::npos) << r.output;
  // The seed just meets it (0.4 % margin in roll); a 440 mm square (2.2 % smaller) does not.
  EXPECT_NE(r.output.find("target.side_mm = 450 ("), std::string::npos) << r.output;
  const RunResult budget = P4pcal("budget --config " + out);
  EXPECT_EQ(budget.exit_code, 0) << budget.output;
  // The design file says where it came from and what it meets.
  EXPECT_EQ(ReadFile(out).value().rfind("# p4pcal design from built-in seed design: target.side_mm = ", 0), 0u);

  const RunResult unmet = P4pcal("design --required-sigma 1,0.001,1 --vary target.side_mm=100:500:100");
  EXPECT_EQ(unmet.exit_code, 3) << unmet.output;
  EXPECT_NE(unmet.output.find("binding: pitch"), std::string::npos) << unmet.output;
  // Usage errors name the flag; bad keys name the key; nothing is written.
  const std::string missing = (dir / "never.yaml").string();
  EXPECT_EQ(P4pcal("design --vary target.side_mm=1:2").exit_code, 2);
  EXPECT_EQ(P4pcal("design --required-sigma 0.1,0.1,0.1").exit_code, 2);
  const RunResult bad_vary = P4pcal("design --required-sigma 0.1,0.1,0.1 --vary target.side_mm=9:1");
  EXPECT_EQ(bad_vary.exit_code, 2);
  EXPECT_NE(bad_vary.output.find("--vary: target.side_mm"), std::string::npos) << bad_vary.output;
  const RunResult bad_key =
      P4pcal("design --required-sigma 0.1,0.1,0.1 --vary target.sid_mm=1:2 --output " + missing);
  EXPECT_EQ(bad_key.exit_code, 1);
  EXPECT_NE(bad_key.output.find("target.sid_mm"), std::string::npos) << bad_key.output;
  EXPECT_FALSE(std::filesystem::exists(missing));
  EXPECT_EQ(P4pcal("design --required-sigma 0.1,0.1,0.1 --vary target.side_mm=1:2 --cost weight").exit_code, 2);
}

}  // namespace
}  // namespace p4pcal

namespace p4pcal {
namespace {

// The largest total 1-sigma of any axis of any working point of a rig design (rig_budget.h).
double WorstPointSigma(const SystemDesign& design) {
  double worst = 0;
  for (const RigPointBudget& b : ComputeRigBudget(design).value()) worst = std::max(worst, b.Sigma(b.Total()).maxCoeff());
  return worst;
}

// A rig's point requirement alone (data/stereo_rig_design.yaml, its 1.5 m point binding): the
// smallest baseline whose budget meets 4 mm, one step less does not, and an independent Monte Carlo
// (another seed) confirms it within three standard errors of an RMS.
TEST(DesignSearch, TheSmallestBaselineThatMeetsAPointSigma) {
  const std::string path = std::string(P4PCAL_SOURCE_DIR) + "/data/stereo_rig_design.yaml";
  DesignSearchOptions options;
  options.required_point_sigma_mm = 4;
  options.vary = DesignVariable::ParseList("rig.baseline_mm=50:600:10").value();
  options.cost = DesignCostSpec::Parse("rig.baseline_mm", options.vary).value();
  options.trials = 4000;
  const DesignBuilder build = DesignTextBuilder(ReadFile(path).value(), path, {"rig.baseline_mm"});
  StatusOr<DesignSearchResult> r = SearchDesigns(build, options);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(r->met);
  const double baseline = r->chosen.values[0];
  EXPECT_LE(WorstPointSigma(r->design), 4.0);
  EXPECT_GT(WorstPointSigma(build({baseline - 10}).value()), 4.0) << baseline;
  RigSimulationOptions mc;
  mc.trials = 4000;
  mc.seed = 20261225;
  const std::vector<RigPointSimulation> rows =
      SimulateRigBudget(DesignRig(r->design).value(), r->design.rig->points_mm, 0.3, mc).value();
  for (const RigPointSimulation& row : rows) EXPECT_LE(row.rms_mm.maxCoeff(), 4.0 * (1 + 3 / std::sqrt(2.0 * mc.trials)));
  std::printf("smallest baseline %g mm: worst point sigma %.4f mm (Monte Carlo %.4f)\n", baseline, r->chosen.worst_point_sigma_mm,
              r->monte_carlo_worst_point_rms_mm);
}

}  // namespace
}  // namespace p4pcal
