#include "mantis_detection/cascade.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace mantis::detection
{

IntegralImages::IntegralImages(const cv::Mat & image)
{
  if (image.empty() || image.type() != CV_32FC1) {
    throw std::invalid_argument("IntegralImages: image must be a non-empty CV_32FC1");
  }
  cv::integral(image, sum_, sq_, tilted_, CV_64F, CV_64F);
  size_ = image.size();
}

double IntegralImages::rect_sum(int x, int y, int w, int h) const
{
  return sum_.at<double>(y, x) - sum_.at<double>(y, x + w) - sum_.at<double>(y + h, x) +
         sum_.at<double>(y + h, x + w);
}

double IntegralImages::rect_sq_sum(int x, int y, int w, int h) const
{
  return sq_.at<double>(y, x) - sq_.at<double>(y, x + w) - sq_.at<double>(y + h, x) +
         sq_.at<double>(y + h, x + w);
}

double IntegralImages::tilted_sum(int x, int y, int w, int h) const
{
  if (x - h < 0 || x + w > size_.width || y + w + h > size_.height || y < 0) {
    throw std::invalid_argument("IntegralImages::tilted_sum: rectangle leaves the image");
  }
  return tilted_.at<double>(y, x) - tilted_.at<double>(y + h, x - h) -
         tilted_.at<double>(y + w, x + w) + tilted_.at<double>(y + w + h, x + w - h);
}

double HaarFeature::evaluate(const IntegralImages & ii, cv::Point o, cv::Size window, double min_std) const
{
  const double n = static_cast<double>(window.area());
  const double s = ii.rect_sum(o.x, o.y, window.width, window.height);
  const double s2 = ii.rect_sq_sum(o.x, o.y, window.width, window.height);
  const double sd = std::max(std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n))), min_std);
  double v = 0.0;
  for (int k = 0; k < num_rects; ++k) {
    const cv::Rect & r = rects[static_cast<std::size_t>(k)].rect;
    const double rs = tilted ? ii.tilted_sum(o.x + r.x, o.y + r.y, r.width, r.height) :
      ii.rect_sum(o.x + r.x, o.y + r.y, r.width, r.height);
    v += rects[static_cast<std::size_t>(k)].weight * rs;
  }
  const double area = (tilted ? 2.0 : 1.0) * rects[0].rect.area();
  return v / (area * sd);
}

std::vector<HaarFeature> generate_haar_features(cv::Size window, int count, std::uint64_t seed)
{
  if (window.width < 6 || window.height < 6 || count < 1) {
    throw std::invalid_argument("generate_haar_features: window must be at least 6x6 and count >= 1");
  }
  std::mt19937_64 rng(seed);
  auto uni = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const int ww = window.width;
  const int wh = window.height;
  std::vector<HaarFeature> out;
  while (static_cast<int>(out.size()) < count) {
    HaarFeature f;
    f.type = static_cast<HaarType>(uni(0, 6));
    switch (f.type) {
      case HaarType::kEdgeHorizontal: {  // left + / right -
        const int w = uni(1, ww / 2), h = uni(1, wh);
        const int x = uni(0, ww - 2 * w), y = uni(0, wh - h);
        f.num_rects = 2;
        f.rects[0] = {cv::Rect(x, y, w, h), 1.0};
        f.rects[1] = {cv::Rect(x + w, y, w, h), -1.0};
        break;
      }
      case HaarType::kEdgeVertical: {
        const int w = uni(1, ww), h = uni(1, wh / 2);
        const int x = uni(0, ww - w), y = uni(0, wh - 2 * h);
        f.num_rects = 2;
        f.rects[0] = {cv::Rect(x, y, w, h), 1.0};
        f.rects[1] = {cv::Rect(x, y + h, w, h), -1.0};
        break;
      }
      case HaarType::kLineHorizontal: {
        const int w = uni(1, ww / 3), h = uni(1, wh);
        const int x = uni(0, ww - 3 * w), y = uni(0, wh - h);
        f.num_rects = 3;
        f.rects[0] = {cv::Rect(x, y, w, h), 1.0};
        f.rects[1] = {cv::Rect(x + w, y, w, h), -2.0};
        f.rects[2] = {cv::Rect(x + 2 * w, y, w, h), 1.0};
        break;
      }
      case HaarType::kLineVertical: {
        const int w = uni(1, ww), h = uni(1, wh / 3);
        const int x = uni(0, ww - w), y = uni(0, wh - 3 * h);
        f.num_rects = 3;
        f.rects[0] = {cv::Rect(x, y, w, h), 1.0};
        f.rects[1] = {cv::Rect(x, y + h, w, h), -2.0};
        f.rects[2] = {cv::Rect(x, y + 2 * h, w, h), 1.0};
        break;
      }
      case HaarType::kCentreSurround: {  // surround + / centre -
        const int w = uni(1, ww / 3), h = uni(1, wh / 3);
        const int x = uni(0, ww - 3 * w), y = uni(0, wh - 3 * h);
        f.num_rects = 2;
        f.rects[0] = {cv::Rect(x, y, 3 * w, 3 * h), 1.0};
        f.rects[1] = {cv::Rect(x + w, y + h, w, h), -9.0};
        break;
      }
      case HaarType::kEdgeTilted:
      case HaarType::kLineTilted: {
        // Tilted rectangles (x, y, w, h) need x - h >= 0, x + w <= W, y + w + h <= H; the
        // neighbouring rectangle along the w direction starts at (x + w, y + w).
        const int parts = f.type == HaarType::kEdgeTilted ? 2 : 3;
        const int w = uni(1, std::max(1, std::min(ww, wh) / (parts + 1)));
        const int h = uni(1, std::max(1, std::min(ww, wh) / (parts + 1)));
        if (h + parts * w > ww || parts * w + h > wh) {
          continue;
        }
        const int x = uni(h, ww - parts * w);
        const int y = uni(0, wh - parts * w - h);
        f.tilted = true;
        f.num_rects = parts;
        for (int k = 0; k < parts; ++k) {
          const double weight = parts == 2 ? (k == 0 ? 1.0 : -1.0) : (k == 1 ? -2.0 : 1.0);
          f.rects[static_cast<std::size_t>(k)] = {cv::Rect(x + k * w, y + k * w, w, h), weight};
        }
        break;
      }
    }
    out.push_back(f);
  }
  return out;
}

FeatureMatrix haar_feature_matrix(const std::vector<cv::Mat> & windows,
  const std::vector<HaarFeature> & features, double min_std)
{
  FeatureMatrix m;
  m.cols = static_cast<int>(features.size());
  m.rows = static_cast<int>(windows.size());
  m.data.resize(static_cast<std::size_t>(m.rows) * features.size());
  for (int i = 0; i < m.rows; ++i) {
    const IntegralImages ii(windows[static_cast<std::size_t>(i)]);
    for (std::size_t k = 0; k < features.size(); ++k) {
      m.row(i)[k] = static_cast<float>(features[k].evaluate(ii, {0, 0}, ii.size(), min_std));
    }
  }
  return m;
}

void validate(const CascadeParams & p)
{
  if (p.max_stages < 1 || p.max_stumps_per_stage < 1 || !(p.stage_hit_rate > 0.0 && p.stage_hit_rate <= 1.0) ||
    !(p.stage_false_alarm > 0.0 && p.stage_false_alarm < 1.0))
  {
    throw std::invalid_argument(
      "CascadeParams: need max_stages >= 1, max_stumps_per_stage >= 1, stage_hit_rate in (0, 1], "
      "stage_false_alarm in (0, 1)");
  }
}

void Cascade::train(const FeatureMatrix & pos, const FeatureMatrix & neg, const CascadeParams & params)
{
  validate(params);
  if (pos.rows < 1 || neg.rows < 1 || pos.cols != neg.cols) {
    throw std::invalid_argument("Cascade::train: need positives and negatives with the same feature count");
  }
  stages_.clear();
  std::vector<int> neg_left(static_cast<std::size_t>(neg.rows));
  for (int i = 0; i < neg.rows; ++i) {
    neg_left[static_cast<std::size_t>(i)] = i;
  }
  const int f = pos.cols;
  for (int stage = 0; stage < params.max_stages && !neg_left.empty(); ++stage) {
    FeatureMatrix m;
    m.cols = f;
    std::vector<int> labels;
    std::vector<double> weights;
    const double wp = 0.5 / pos.rows;
    const double wn = 0.5 / static_cast<double>(neg_left.size());
    for (int i = 0; i < pos.rows; ++i) {
      m.data.insert(m.data.end(), pos.row(i), pos.row(i) + f);
      labels.push_back(1);
      weights.push_back(wp);
    }
    for (int i : neg_left) {
      m.data.insert(m.data.end(), neg.row(i), neg.row(i) + f);
      labels.push_back(-1);
      weights.push_back(wn);
    }
    m.rows = static_cast<int>(labels.size());
    BoostedClassifier full;
    BoostParams bp;
    bp.rounds = params.max_stumps_per_stage;
    full.train(m, labels, bp, weights);
    // Smallest prefix of stumps whose hit-rate threshold gives the target false-alarm rate.
    std::vector<double> score(static_cast<std::size_t>(m.rows), 0.0);
    const auto & stumps = full.stumps();
    std::size_t chosen = stumps.size();
    double thr = 0.0;
    double fa = 1.0;
    double hit = 1.0;
    for (std::size_t k = 0; k < stumps.size(); ++k) {
      const Stump & s = stumps[k];
      for (int i = 0; i < m.rows; ++i) {
        score[static_cast<std::size_t>(i)] += s.output(m.row(i)[s.feature]);
      }
      std::vector<double> ps(score.begin(), score.begin() + pos.rows);
      std::sort(ps.begin(), ps.end(), std::greater<double>());
      const auto need = static_cast<std::size_t>(std::ceil(params.stage_hit_rate * pos.rows - 1e-9));
      thr = ps[std::max<std::size_t>(need, 1) - 1];
      int passed_neg = 0;
      for (int i = pos.rows; i < m.rows; ++i) {
        passed_neg += score[static_cast<std::size_t>(i)] >= thr ? 1 : 0;
      }
      int passed_pos = 0;
      for (int i = 0; i < pos.rows; ++i) {
        passed_pos += score[static_cast<std::size_t>(i)] >= thr ? 1 : 0;
      }
      fa = static_cast<double>(passed_neg) / static_cast<double>(neg_left.size());
      hit = static_cast<double>(passed_pos) / pos.rows;
      if (fa <= params.stage_false_alarm) {
        chosen = k + 1;
        break;
      }
    }
    CascadeStage st;
    st.classifier.set_stumps(std::vector<Stump>(stumps.begin(), stumps.begin() + static_cast<std::ptrdiff_t>(chosen)), f);
    st.threshold = thr;
    st.hit_rate = hit;
    st.false_alarm = fa;
    std::vector<int> next;
    for (int i : neg_left) {
      if (st.classifier.score(neg.row(i)) >= thr) {
        next.push_back(i);
      }
    }
    neg_left.swap(next);
    stages_.push_back(std::move(st));
  }
}

bool Cascade::stage_accepts(int stage, const float * x) const
{
  const auto & s = stages_.at(static_cast<std::size_t>(stage));
  return s.classifier.score(x) >= s.threshold;
}

int Cascade::stages_passed(const float * x) const
{
  int k = 0;
  while (k < num_stages() && stage_accepts(k, x)) {
    ++k;
  }
  return k;
}

bool Cascade::accept(const float * x) const
{
  return stages_passed(x) == num_stages();
}

namespace
{
void check(const std::vector<const Cascade *> & c, const std::vector<const float *> & f)
{
  if (c.empty() || c.size() != f.size()) {
    throw std::invalid_argument("combine: need one feature vector per cascade");
  }
}
}  // namespace

CombinedResult combine_serial(const std::vector<const Cascade *> & cascades,
  const std::vector<const float *> & features)
{
  check(cascades, features);
  CombinedResult r;
  for (std::size_t c = 0; c < cascades.size(); ++c) {
    for (int s = 0; s < cascades[c]->num_stages(); ++s) {
      ++r.stages_evaluated;
      if (!cascades[c]->stage_accepts(s, features[c])) {
        return r;
      }
    }
  }
  r.accepted = true;
  return r;
}

CombinedResult combine_interleaved(const std::vector<const Cascade *> & cascades,
  const std::vector<const float *> & features)
{
  check(cascades, features);
  CombinedResult r;
  int max_stages = 0;
  for (const auto * c : cascades) {
    max_stages = std::max(max_stages, c->num_stages());
  }
  for (int s = 0; s < max_stages; ++s) {
    for (std::size_t c = 0; c < cascades.size(); ++c) {
      if (s >= cascades[c]->num_stages()) {
        continue;
      }
      ++r.stages_evaluated;
      if (!cascades[c]->stage_accepts(s, features[c])) {
        return r;
      }
    }
  }
  r.accepted = true;
  return r;
}

}  // namespace mantis::detection
