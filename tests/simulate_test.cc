#include "p4pcal/simulate.h"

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

TEST(Simulate, SameSeedSameNumbersWhateverTheThreadCount) {
  SimulateOptions one;
  one.trials = 300;
  one.seed = 7;
  SimulateOptions two = one;
  two.threads = 2;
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
