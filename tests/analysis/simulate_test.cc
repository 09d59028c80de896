// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/analysis/simulate.h"

#include <cstdio>

#include "p4pcal/analysis/design.h"
#include "p4pcal/estimators/covariance.h"
#include "p4pcal/formats/simulation_report.h"

#include <gtest/gtest.h>

#include "test_scenes.h"

namespace p4pcal {
namespace {

SystemDesign SmallDesign() {
  SystemDesign d = testing::Seed();
  d.attitudes = {d.attitudes[5]};
  d.estimators = {Estimator::kPaper, Estimator::kClosedForm};
  return d;
}

// A share of the rows is the whole run's rows to the last bit: each row keeps its seed and the
// whole run's threshold for its ratio; the shares in order are the whole (CSV text compared).
TEST(Simulate, SharesOfTheRowsAreTheWholeRunsRows) {
  SimulateOptions options;
  options.trials = 200;
  options.seed = 11;
  options.run.threads = 2;
  const std::vector<SimulationRow> whole = Simulate(SmallDesign(), options).value();
  ASSERT_EQ(whole.size(), 12u);  // 1 attitude x 2 estimators x 6 sources
  for (int n : {2, 5, 12, 30}) {
    std::vector<SimulationRow> joined;
    for (int k = 0; k < n; ++k) {
      options.shard = Shard{k, n};
      const std::vector<SimulationRow> part = Simulate(SmallDesign(), options).value();
      joined.insert(joined.end(), part.begin(), part.end());
    }
    EXPECT_EQ(SimulationCsv(joined, options.noise_model), SimulationCsv(whole, options.noise_model)) << n;
  }
  options.shard = Shard{3, 3};
  EXPECT_FALSE(Simulate(SmallDesign(), options).ok());
}

TEST(Simulate, SameSeedSameNumbersWhateverTheThreadCount) {
  SimulateOptions one;
  one.trials = 300;
  one.seed = 7;
  SimulateOptions two = one;
  two.run.threads = 2;
  const auto a = Simulate(SmallDesign(), one).value();
  const auto b = Simulate(SmallDesign(), two).value();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].mean, b[i].mean);
    EXPECT_EQ(a[i].std_dev, b[i].std_dev);
    EXPECT_EQ(a[i].max_abs, b[i].max_abs);
  }
  SimulateOptions other = one;
  other.seed = 8;
  EXPECT_NE(Simulate(SmallDesign(), other).value()[0].std_dev, a[0].std_dev);
}

// Image noise alone: standard deviation against the RSS prediction. 4000 trials: standard
// error of a standard deviation 1/sqrt(2N) = 1.1 %; 5 % is > 4 standard errors. Systematic
// sources: one trial is the exact effect, within 2 % (the first-order remainder, see
// budget_test) of the worst case.
TEST(Simulate, AgreesWithTheBudget) {
  SimulateOptions options;
  options.trials = 4000;
  for (NoiseModel model : {NoiseModel::kGaussian, NoiseModel::kUniform, NoiseModel::kRandomSign}) {
    options.noise_model = model;
    const std::vector<SimulationRow> rows = Simulate(SmallDesign(), options).value();
    for (const SimulationRow& r : rows) {
      if (r.source == BudgetSource::kImageNoise) {
        EXPECT_NEAR(r.std_dev(0) / r.predicted(0), 1.0, 0.05) << NoiseModelName(model);
      } else if (r.source == BudgetSource::kPrincipalPoint) {
        EXPECT_EQ(r.trials, 1);
        EXPECT_NEAR(r.mean(0), r.predicted(0), 0.02 * std::abs(r.predicted(0)) + 1e-9);
      }
    }
  }
  EXPECT_FALSE(ParseNoiseModel("laplace").ok());
  SimulateOptions bad;
  bad.trials = 1;
  EXPECT_FALSE(Simulate(SmallDesign(), bad).ok());
}

}  // namespace
}  // namespace p4pcal

namespace p4pcal {
namespace {

// Issue acceptance for the closed forms (the refined estimator's is in refine_test), through
// Simulate() itself: at the seed's nine attitudes, Gaussian 0.3 px and a (10, 10) px principal
// point error, 20000 seeded trials. The image_noise row's standard deviation of all six
// quantities is within 3 % of the first-order prediction (standard error 1/sqrt(2N) = 0.5 %)
// and its mean within 4 standard errors of zero; the total row (both sources in every trial)
// has the image noise's spread (3 %) around the principal point's first-order bias (5 % of it,
// as CheckSystematic, plus 4 standard errors of the mean).
TEST(SimulateAcceptance, ClosedFormsMatchTheirBudgetAtTheSeedAttitudes) {
  SystemDesign design = testing::Seed();
  design.errors = {};
  design.errors.image_noise_px = 0.3;
  design.errors.principal_point_px = {10, 10};
  design.estimators = {Estimator::kPaper, Estimator::kClosedForm};
  SimulateOptions options;
  options.trials = 20000;
  options.run.threads = 2;
  options.sources = {BudgetSource::kImageNoise, BudgetSource::kPrincipalPoint, BudgetSource::kTotal};
  const std::vector<SimulationRow> rows = Simulate(design, options).value();
  ASSERT_EQ(rows.size(), 9u * 2 * 3);
  for (size_t i = 0; i < rows.size(); i += 3) {
    const SimulationRow &noise = rows[i], &bias = rows[i + 1], &total = rows[i + 2];
    ASSERT_EQ(noise.source, BudgetSource::kImageNoise);
    ASSERT_EQ(total.source, BudgetSource::kTotal);
    const std::string where = std::string(EstimatorName(noise.estimator)) + " azimuth " +
                              std::to_string(DegFromRad(noise.attitude.azimuth_rad));
    EXPECT_EQ(noise.failures + total.failures, 0) << where;
    for (int q = 0; q < 6; ++q) {
      const double se = noise.predicted(q) / std::sqrt(options.trials);
      EXPECT_NEAR(noise.std_dev(q) / noise.predicted(q), 1.0, 0.03) << where << " q" << q;
      EXPECT_LT(std::abs(noise.mean(q)), 4 * se) << where << " q" << q;
      EXPECT_NEAR(total.std_dev(q) / noise.predicted(q), 1.0, 0.03) << where << " q" << q;
      EXPECT_NEAR(total.mean(q), bias.predicted(q), 0.05 * std::abs(bias.predicted(q)) + 4 * se) << where << " q" << q;
    }
  }
}

std::vector<SimulationRow> SystematicRows(std::vector<Estimator> estimators, double scale) {
  SystemDesign design = testing::Seed();
  design.estimators = std::move(estimators);
  design.errors.image_noise_px = 0;
  design.errors.target_points_mm = 0;
  design.errors.principal_point_px *= scale;
  design.errors.focal_length_percent *= scale;
  design.errors.distortion_percent *= scale;
  SimulateOptions options;
  options.trials = 2;  // the random sources are zero here
  return Simulate(design, options).value();
}

int CheckSystematic(const std::vector<SimulationRow>& rows) {
  int checked = 0;
  for (const SimulationRow& r : rows) {
    if (IsRandomSource(r.source) || r.source == BudgetSource::kTotal) continue;
    for (int q = 0; q < 6; ++q) {
      const double floor = q < 3 ? RadFromDeg(1e-5) : 1e-4;
      EXPECT_NEAR(r.mean(q), r.predicted(q), std::max(0.05 * std::abs(r.predicted(q)), floor))
          << EstimatorName(r.estimator) << " " << BudgetSourceName(r.source) << " q" << q
          << " attitude " << DegFromRad(r.attitude.azimuth_rad);
      ++checked;
    }
  }
  return checked;
}

// Systematic sources: the simulated bias (one exact trial) agrees with the first-order
// prediction within 5 % or 1e-5 deg (1e-4 mm) at every seed attitude: for the closed forms at
// the seed's error sizes (10 px, 1 %, 0.1 %).
TEST(SimulateAcceptance, SystematicBiasMatchesFirstOrderForTheClosedForms) {
  EXPECT_EQ(CheckSystematic(SystematicRows({Estimator::kPaper, Estimator::kClosedForm}, 1.0)),
            9 * 2 * 3 * 6);
}

// The refined estimator cannot absorb a principal point or focal error exactly (a rigid pose
// leaves residuals), so its bias has a second-order part: at the seed's 10 px it reaches
// ~6e-4 deg in the small components (docs/beyond-four-points.md). At a tenth of the seed's
// errors the criterion holds, and the departure from first order scales as the square of the
// error (ratio 100 for a factor 10), which is what makes it second order.
TEST(SimulateAcceptance, RefinedBiasIsFirstOrderPlusASecondOrderRemainder) {
  EXPECT_EQ(CheckSystematic(SystematicRows({Estimator::kRefined}, 0.1)), 9 * 3 * 6);
  const auto large = SystematicRows({Estimator::kRefined}, 1.0);
  const auto small = SystematicRows({Estimator::kRefined}, 0.1);
  ASSERT_EQ(large.size(), small.size());
  int ratios = 0;
  for (size_t i = 0; i < large.size(); ++i) {
    if (large[i].source != BudgetSource::kPrincipalPoint) continue;
    for (int q = 0; q < 3; ++q) {
      const double big = std::abs(large[i].mean(q) - large[i].predicted(q));
      const double tiny = std::abs(small[i].mean(q) - small[i].predicted(q));
      if (big < RadFromDeg(1e-4)) continue;  // too small to measure a ratio
      EXPECT_NEAR(big / tiny, 100.0, 15.0) << "attitude row " << i << " q" << q;
      ++ratios;
    }
  }
  EXPECT_GE(ratios, 4);
}

}  // namespace
}  // namespace p4pcal
