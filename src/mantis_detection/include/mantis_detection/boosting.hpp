// Gentle AdaBoost (Friedman, Hastie, Tibshirani 2000) over regression stumps.
//
// Each round fits, by weighted least squares, a stump f(x) = a if x[feature] > threshold else b
// to the labels y in {-1, +1}, adds it to the model F, and reweights w_i <- w_i exp(-y_i f(x_i)).
// F(x) = sum of stumps is a log-odds-like score: P(y = +1 | x) ~= 1 / (1 + exp(-2 F(x))).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mantis::detection
{

struct Stump
{
  int feature = 0;
  float threshold = 0.0f;
  double above = 0.0;  ///< output where x[feature] > threshold
  double below = 0.0;  ///< output otherwise
  /// The stump's output for feature value x.
  double output(float x) const { return x > threshold ? above : below; }
};

struct BoostParams
{
  int rounds = 100;
  /// Stop early when a round's best stump reduces the weighted squared error by less than this
  /// fraction of the total weight (the data is then fitted).
  double min_improvement = 1e-9;
};

void validate(const BoostParams & params);

/// Row-major sample matrix: `rows` samples of `cols` features.
struct FeatureMatrix
{
  int rows = 0;
  int cols = 0;
  std::vector<float> data;
  const float * row(int i) const { return data.data() + static_cast<std::size_t>(i) * cols; }
  float * row(int i) { return data.data() + static_cast<std::size_t>(i) * cols; }
};

class BoostedClassifier
{
public:
  BoostedClassifier() = default;

  /// Trains on labels in {-1, +1} with optional initial weights (empty = uniform). Deterministic
  /// (ties between stumps go to the lowest feature index, then the lowest threshold).
  /// Throws std::invalid_argument on mismatched sizes or labels outside {-1, +1}.
  void train(const FeatureMatrix & x, const std::vector<int> & labels,
    const BoostParams & params, const std::vector<double> & initial_weights = {});

  /// F(x): sum of the stumps; x has at least num_features() entries.
  double score(const float * x) const;
  /// 1 / (1 + exp(-2 F(x))).
  double probability(const float * x) const;

  const std::vector<Stump> & stumps() const { return stumps_; }
  /// Mean exponential loss mean_i exp(-y_i F(x_i)) on the training set after each round.
  const std::vector<double> & training_loss() const { return loss_; }
  /// Number of features the model was trained on.
  int num_features() const { return num_features_; }
  /// Sorted indices of the features used by at least one stump.
  std::vector<int> used_features() const;
  /// Renumbers stump features through `old_to_new` (-1 entries must be unused).
  void remap_features(const std::vector<int> & old_to_new, int new_num_features);

  /// YAML text (also valid as a mapping for yaml-cpp) holding every stump.
  std::string to_yaml() const;
  static BoostedClassifier from_yaml(const std::string & text);

  void set_stumps(std::vector<Stump> stumps, int num_features);

private:
  std::vector<Stump> stumps_;
  std::vector<double> loss_;
  int num_features_ = 0;
};

}  // namespace mantis::detection
