#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mantis_detection/boosting.hpp"

using namespace mantis::detection;

namespace
{
// Two Gaussian classes in 2-D: means (+-1, 0), unit variance. The Bayes rule is x0 > 0 with
// accuracy Phi(1) = 0.8413.
void noisy_problem(int n, std::uint64_t seed, FeatureMatrix & x, std::vector<int> & y)
{
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  x.rows = n;
  x.cols = 2;
  x.data.resize(static_cast<std::size_t>(n) * 2);
  y.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int label = (i % 2 == 0) ? 1 : -1;
    y[static_cast<std::size_t>(i)] = label;
    x.row(i)[0] = static_cast<float>(label) + g(rng);
    x.row(i)[1] = g(rng);
  }
}

double accuracy(const BoostedClassifier & c, const FeatureMatrix & x, const std::vector<int> & y)
{
  int ok = 0;
  for (int i = 0; i < x.rows; ++i) {
    ok += ((c.score(x.row(i)) > 0.0) == (y[static_cast<std::size_t>(i)] > 0)) ? 1 : 0;
  }
  return static_cast<double>(ok) / x.rows;
}
}  // namespace

TEST(Boosting, SeparableDataReachesZeroTrainingError)
{
  // A centred square of positives on a 20x20 grid: several stumps are needed (an additive model
  // can express the AND of two intervals).
  FeatureMatrix x;
  std::vector<int> y;
  x.cols = 2;
  for (int a = 0; a < 20; ++a) {
    for (int b = 0; b < 20; ++b) {
      x.data.push_back(static_cast<float>(a));
      x.data.push_back(static_cast<float>(b));
      y.push_back((a >= 5 && a <= 14 && b >= 5 && b <= 14) ? 1 : -1);
      ++x.rows;
    }
  }
  BoostedClassifier c;
  BoostParams p;
  p.rounds = 60;
  c.train(x, y, p);
  EXPECT_DOUBLE_EQ(accuracy(c, x, y), 1.0);
  // Training loss decreases.
  ASSERT_GE(c.training_loss().size(), 2u);
  EXPECT_LT(c.training_loss().back(), c.training_loss().front());
  for (std::size_t i = 1; i < c.training_loss().size(); ++i) {
    EXPECT_LE(c.training_loss()[i], c.training_loss()[i - 1] + 1e-12);
  }
}

TEST(Boosting, NoisyProblemNearBayesAccuracy)
{
  FeatureMatrix train;
  std::vector<int> ytrain;
  noisy_problem(2000, 1, train, ytrain);
  FeatureMatrix test;
  std::vector<int> ytest;
  noisy_problem(4000, 2, test, ytest);
  BoostedClassifier c;
  BoostParams p;
  p.rounds = 30;
  c.train(train, ytrain, p);
  const double acc = accuracy(c, test, ytest);
  EXPECT_GT(acc, 0.8413 - 0.025);
  EXPECT_LT(acc, 0.8413 + 0.025);
  // Probabilities are calibrated-ish: near 0.5 on the boundary, high far on the positive side.
  const float boundary[2] = {0.0f, 0.0f};
  const float far[2] = {3.0f, 0.0f};
  EXPECT_NEAR(c.probability(boundary), 0.5, 0.25);
  EXPECT_GT(c.probability(far), 0.9);
}

TEST(Boosting, DeterministicAndRoundTripsThroughYaml)
{
  FeatureMatrix x;
  std::vector<int> y;
  noisy_problem(500, 3, x, y);
  BoostParams p;
  p.rounds = 20;
  BoostedClassifier a;
  BoostedClassifier b;
  a.train(x, y, p);
  b.train(x, y, p);
  ASSERT_EQ(a.stumps().size(), b.stumps().size());
  for (int i = 0; i < x.rows; ++i) {
    EXPECT_EQ(a.score(x.row(i)), b.score(x.row(i)));
  }
  const BoostedClassifier c = BoostedClassifier::from_yaml(a.to_yaml());
  ASSERT_EQ(c.stumps().size(), a.stumps().size());
  EXPECT_EQ(c.num_features(), 2);
  for (int i = 0; i < x.rows; ++i) {
    EXPECT_EQ(a.score(x.row(i)), c.score(x.row(i)));
  }
  EXPECT_THROW(BoostedClassifier::from_yaml("stumps: []"), std::invalid_argument);
}

TEST(Boosting, WeightsAndLabelsAreValidated)
{
  FeatureMatrix x;
  std::vector<int> y;
  noisy_problem(10, 4, x, y);
  BoostedClassifier c;
  std::vector<int> bad = y;
  bad[0] = 0;
  EXPECT_THROW(c.train(x, bad, BoostParams{}), std::invalid_argument);
  EXPECT_THROW(c.train(x, y, BoostParams{}, std::vector<double>(3, 1.0)), std::invalid_argument);
  // Weighting all positives to zero makes the model predict negative everywhere.
  std::vector<double> w(10, 1.0);
  for (int i = 0; i < 10; i += 2) {
    w[static_cast<std::size_t>(i)] = 0.0;
  }
  BoostParams p;
  p.rounds = 5;
  c.train(x, y, p, w);
  for (int i = 0; i < 10; ++i) {
    EXPECT_LT(c.score(x.row(i)), 0.0);
  }
}
