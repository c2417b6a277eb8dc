#include "mantis_detection/boosting.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace mantis::detection
{

void validate(const BoostParams & params)
{
  if (params.rounds < 1) {
    throw std::invalid_argument("BoostParams.rounds must be >= 1, got " + std::to_string(params.rounds));
  }
  if (!(params.min_improvement >= 0.0)) {
    throw std::invalid_argument("BoostParams.min_improvement must be >= 0");
  }
}

void BoostedClassifier::train(const FeatureMatrix & x, const std::vector<int> & labels,
  const BoostParams & params, const std::vector<double> & initial_weights)
{
  validate(params);
  const int n = x.rows;
  const int f = x.cols;
  if (n < 1 || f < 1 || x.data.size() != static_cast<std::size_t>(n) * static_cast<std::size_t>(f)) {
    throw std::invalid_argument("BoostedClassifier::train: feature matrix is empty or inconsistent");
  }
  if (labels.size() != static_cast<std::size_t>(n)) {
    throw std::invalid_argument("BoostedClassifier::train: labels size differs from sample count");
  }
  for (int y : labels) {
    if (y != 1 && y != -1) {
      throw std::invalid_argument("BoostedClassifier::train: labels must be -1 or +1");
    }
  }
  std::vector<double> w(static_cast<std::size_t>(n), 1.0 / n);
  if (!initial_weights.empty()) {
    if (initial_weights.size() != static_cast<std::size_t>(n)) {
      throw std::invalid_argument("BoostedClassifier::train: initial_weights size differs from sample count");
    }
    const double s = std::accumulate(initial_weights.begin(), initial_weights.end(), 0.0);
    if (!(s > 0.0)) {
      throw std::invalid_argument("BoostedClassifier::train: initial_weights must sum to > 0");
    }
    for (int i = 0; i < n; ++i) {
      if (!(initial_weights[static_cast<std::size_t>(i)] >= 0.0)) {
        throw std::invalid_argument("BoostedClassifier::train: negative initial weight");
      }
      w[static_cast<std::size_t>(i)] = initial_weights[static_cast<std::size_t>(i)] / s;
    }
  }
  num_features_ = f;
  stumps_.clear();
  loss_.clear();

  // Presort every feature once.
  std::vector<std::vector<int>> order(static_cast<std::size_t>(f));
  for (int j = 0; j < f; ++j) {
    auto & o = order[static_cast<std::size_t>(j)];
    o.resize(static_cast<std::size_t>(n));
    std::iota(o.begin(), o.end(), 0);
    std::stable_sort(o.begin(), o.end(), [&](int a, int b) {
      return x.row(a)[j] < x.row(b)[j];
    });
  }
  std::vector<double> model(static_cast<std::size_t>(n), 0.0);

  for (int round = 0; round < params.rounds; ++round) {
    double w_tot = 0.0;
    double s_tot = 0.0;
    for (int i = 0; i < n; ++i) {
      w_tot += w[static_cast<std::size_t>(i)];
      s_tot += w[static_cast<std::size_t>(i)] * labels[static_cast<std::size_t>(i)];
    }
    const double base_gain = s_tot * s_tot / w_tot;
    double best_gain = -1.0;
    Stump best;
    for (int j = 0; j < f; ++j) {
      const auto & o = order[static_cast<std::size_t>(j)];
      double wb = 0.0;
      double sb = 0.0;
      for (int k = 0; k + 1 < n; ++k) {
        const int i = o[static_cast<std::size_t>(k)];
        wb += w[static_cast<std::size_t>(i)];
        sb += w[static_cast<std::size_t>(i)] * labels[static_cast<std::size_t>(i)];
        const float v = x.row(i)[j];
        const float v_next = x.row(o[static_cast<std::size_t>(k + 1)])[j];
        if (!(v_next > v)) {
          continue;  // no threshold between equal values
        }
        const double wa = w_tot - wb;
        const double sa = s_tot - sb;
        if (wb <= 0.0 || wa <= 0.0) {
          continue;
        }
        const double gain = sb * sb / wb + sa * sa / wa;
        if (gain > best_gain) {
          best_gain = gain;
          best.feature = j;
          best.threshold = v + 0.5f * (v_next - v);
          if (!(best.threshold > v) || !(best.threshold < v_next)) {
            best.threshold = v;  // adjacent floats: x > v is the same split
          }
          best.above = sa / wa;
          best.below = sb / wb;
        }
      }
    }
    if (best_gain < 0.0) {
      // Every feature is constant: fall back to the weighted-mean constant.
      best = Stump{0, -std::numeric_limits<float>::infinity(), s_tot / w_tot, s_tot / w_tot};
      best_gain = base_gain;
    }
    if (!stumps_.empty() && best_gain - base_gain < params.min_improvement * w_tot) {
      break;
    }
    stumps_.push_back(best);
    double w_sum = 0.0;
    double loss = 0.0;
    for (int i = 0; i < n; ++i) {
      const double fx = best.output(x.row(i)[best.feature]);
      const double y = labels[static_cast<std::size_t>(i)];
      model[static_cast<std::size_t>(i)] += fx;
      w[static_cast<std::size_t>(i)] *= std::exp(-y * fx);
      w_sum += w[static_cast<std::size_t>(i)];
      loss += std::exp(-y * model[static_cast<std::size_t>(i)]);
    }
    for (auto & wi : w) {
      wi /= w_sum;
    }
    loss_.push_back(loss / n);
  }
}

double BoostedClassifier::score(const float * x) const
{
  double s = 0.0;
  for (const auto & st : stumps_) {
    s += st.output(x[st.feature]);
  }
  return s;
}

double BoostedClassifier::probability(const float * x) const
{
  return 1.0 / (1.0 + std::exp(-2.0 * score(x)));
}

std::vector<int> BoostedClassifier::used_features() const
{
  std::set<int> s;
  for (const auto & st : stumps_) {
    s.insert(st.feature);
  }
  return {s.begin(), s.end()};
}

void BoostedClassifier::remap_features(const std::vector<int> & old_to_new, int new_num_features)
{
  for (auto & st : stumps_) {
    if (st.feature >= static_cast<int>(old_to_new.size()) || old_to_new[static_cast<std::size_t>(st.feature)] < 0) {
      throw std::invalid_argument("remap_features: feature " + std::to_string(st.feature) + " has no new index");
    }
    st.feature = old_to_new[static_cast<std::size_t>(st.feature)];
  }
  num_features_ = new_num_features;
}

void BoostedClassifier::set_stumps(std::vector<Stump> stumps, int num_features)
{
  for (const auto & st : stumps) {
    if (st.feature < 0 || st.feature >= num_features) {
      throw std::invalid_argument("set_stumps: stump feature " + std::to_string(st.feature) + " out of range");
    }
  }
  stumps_ = std::move(stumps);
  num_features_ = num_features;
  loss_.clear();
}

std::string BoostedClassifier::to_yaml() const
{
  YAML::Emitter out;
  out.SetFloatPrecision(9);
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "num_features" << YAML::Value << num_features_;
  out << YAML::Key << "stumps" << YAML::Value << YAML::BeginSeq;
  for (const auto & st : stumps_) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "feature" << YAML::Value << st.feature;
    out << YAML::Key << "threshold" << YAML::Value << st.threshold;
    out << YAML::Key << "above" << YAML::Value << st.above;
    out << YAML::Key << "below" << YAML::Value << st.below;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return out.c_str();
}

BoostedClassifier BoostedClassifier::from_yaml(const std::string & text)
{
  const YAML::Node root = YAML::Load(text);
  if (!root["num_features"] || !root["stumps"] || !root["stumps"].IsSequence()) {
    throw std::invalid_argument("boosted classifier YAML: needs keys 'num_features' and 'stumps' (sequence)");
  }
  std::vector<Stump> stumps;
  for (const auto & n : root["stumps"]) {
    for (const char * key : {"feature", "threshold", "above", "below"}) {
      if (!n[key]) {
        throw std::invalid_argument(std::string("boosted classifier YAML: stump lacks '") + key + "'");
      }
    }
    stumps.push_back(Stump{n["feature"].as<int>(), n["threshold"].as<float>(),
        n["above"].as<double>(), n["below"].as<double>()});
  }
  BoostedClassifier c;
  c.set_stumps(std::move(stumps), root["num_features"].as<int>());
  return c;
}

}  // namespace mantis::detection
