#include "mantis_detection/cascade_detector.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace mantis::detection
{

void CascadeDetectorParams::validate() const
{
  auto fail = [](const std::string & what) {
    throw std::invalid_argument("CascadeDetectorParams." + what);
  };
  if (class_name.empty()) {
    fail("class_name is empty");
  }
  if (window_area < 64 || num_features < 1 || jitter_copies < 0 || negatives_per_image < 1 || stride < 1 ||
    keep_last_stages < 0 || max_detections < 1)
  {
    fail("window_area >= 64, num_features/negatives_per_image/stride/max_detections >= 1, others >= 0");
  }
  if (!(scale_step > 1.0) || !(nms_iou >= 0.0 && nms_iou < 1.0)) {
    fail("scale_step > 1 and nms_iou in [0, 1) needed");
  }
  mantis::detection::validate(cascade);
}

namespace
{

double pct(std::vector<double> v, double q)
{
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

std::vector<double> scales_between(double max_scale, double min_scale, double step)
{
  std::vector<double> s;
  for (double v = max_scale; v >= min_scale * (1.0 - 1e-9); v /= step) {
    s.push_back(v);
  }
  return s;
}

/// Window of `box` resized to `window`.
cv::Mat crop(const cv::Mat & ch, const Box & b, cv::Size window)
{
  const double sx = window.width / b.w;
  const double sy = window.height / b.h;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << sx, 0.0, -b.x * sx, 0.0, sy, -b.y * sy);
  cv::Mat out;
  cv::warpAffine(ch, out, m, window, cv::INTER_AREA, cv::BORDER_REPLICATE);
  return out;
}

double sigmoid(double v)
{
  return 1.0 / (1.0 + std::exp(-v));
}

struct Level
{
  double sx = 1.0;
  double sy = 1.0;
  cv::Size size;
};

/// Evaluates stage `k` of a cascade at a window, computing only the features the stage reads.
double stage_score(const Cascade & c, const std::vector<HaarFeature> & feats, const std::vector<int> & used,
  int k, const IntegralImages & ii, cv::Point o, cv::Size win, double min_std, std::vector<float> & f)
{
  for (int j : used) {
    f[static_cast<std::size_t>(j)] = static_cast<float>(feats[static_cast<std::size_t>(j)].evaluate(ii, o, win, min_std));
  }
  return c.stages()[static_cast<std::size_t>(k)].classifier.score(f.data());
}

}  // namespace

cv::Mat CascadeDetector::channel(const SceneRecord & s, CascadeModality m)
{
  const cv::Mat & src = m == CascadeModality::kDepth ? s.depth : s.reflectance;
  if (src.empty() || src.type() != CV_32FC1) {
    throw std::invalid_argument(std::string("CascadeDetector: scene ") + std::to_string(s.id) + " has no " +
      (m == CascadeModality::kDepth ? "depth" : "reflectance") + " image (CV_32FC1)");
  }
  cv::Mat out = src.clone();
  cv::patchNaNs(out, 0.0);
  return out;
}

CascadeDetector CascadeDetector::train(const std::vector<SceneRecord> & scenes, CascadeModality modality,
  const CascadeDetectorParams & params)
{
  params.validate();
  CascadeDetector d;
  d.params_ = params;
  d.modality_ = modality;
  d.min_std_ = modality == CascadeModality::kDepth ? 0.005 : 1.0;
  std::vector<double> aspects, widths;
  for (const auto & s : scenes) {
    for (const auto & l : s.labels) {
      if (l.class_name == params.class_name && !l.difficult && !l.truncated && l.box.w >= 4 && l.box.h >= 4) {
        aspects.push_back(l.box.h / l.box.w);
        widths.push_back(l.box.w);
      }
    }
  }
  if (widths.size() < 3) {
    throw std::invalid_argument("CascadeDetector::train: class '" + params.class_name + "' has fewer than 3 usable labels");
  }
  const double aspect = std::clamp(pct(aspects, 0.5), 0.4, 2.5);
  const int ww = std::clamp(static_cast<int>(std::lround(std::sqrt(params.window_area / aspect))), 10, 40);
  const int wh = std::clamp(static_cast<int>(std::lround(ww * aspect)), 10, 40);
  d.window_ = cv::Size(ww, wh);
  d.max_scale_ = std::min(1.5, ww / std::max(4.0, pct(widths, 0.03)));
  d.min_scale_ = std::min(d.max_scale_, ww / pct(widths, 0.97));
  d.features_ = generate_haar_features(d.window_, params.num_features, params.seed);

  std::mt19937_64 rng(params.seed + 7);
  auto uni = [&rng](double lo, double hi) {return std::uniform_real_distribution<double>(lo, hi)(rng);};
  const auto scales = scales_between(d.max_scale_, d.min_scale_, params.scale_step);
  std::vector<cv::Mat> pos, neg;
  for (const auto & s : scenes) {
    const cv::Mat ch = channel(s, modality);
    std::vector<Box> objs;
    for (const auto & l : s.labels) {
      if (l.class_name != params.class_name) {
        continue;
      }
      objs.push_back(l.box);
      if (l.difficult || l.truncated || l.box.w < 4 || l.box.h < 4) {
        continue;
      }
      pos.push_back(crop(ch, l.box, d.window_));
      for (int j = 0; j < params.jitter_copies; ++j) {
        const double sc = uni(0.95, 1.05);
        pos.push_back(crop(ch, Box{l.box.x + uni(-0.05, 0.05) * l.box.w, l.box.y + uni(-0.05, 0.05) * l.box.h,
          l.box.w * sc, l.box.h * sc}, d.window_));
      }
    }
    int added = 0;
    for (int t = 0; t < 30 * params.negatives_per_image && added < params.negatives_per_image; ++t) {
      const double sc = scales[static_cast<std::size_t>(uni(0.0, static_cast<double>(scales.size()) - 1e-9))];
      const double bw = ww / sc;
      const double bh = wh / sc;
      if (bw >= ch.cols || bh >= ch.rows) {
        continue;
      }
      const Box b{uni(0.0, ch.cols - bw), uni(0.0, ch.rows - bh), bw, bh};
      bool near = false;
      for (const auto & o : objs) {
        near = near || iou(b, o) > 0.3;
      }
      if (!near) {
        neg.push_back(crop(ch, b, d.window_));
        ++added;
      }
    }
  }
  const FeatureMatrix fp = haar_feature_matrix(pos, d.features_, d.min_std_);
  const FeatureMatrix fn = haar_feature_matrix(neg, d.features_, d.min_std_);
  d.cascade_.train(fp, fn, params.cascade);
  for (const auto & st : d.cascade_.stages()) {
    std::set<int> u;
    for (const auto & sp : st.classifier.stumps()) {
      u.insert(sp.feature);
    }
    d.stage_features_.emplace_back(u.begin(), u.end());
  }
  return d;
}

std::vector<Detection> CascadeDetector::detect(const SceneRecord & scene) const
{
  const cv::Mat ch = channel(scene, modality_);
  const int n = cascade_.num_stages();
  const int min_passed = std::max(0, n - params_.keep_last_stages);
  std::vector<Box> boxes;
  std::vector<double> scores;
  std::vector<float> f(features_.size(), 0.0f);
  for (double s : scales_between(max_scale_, min_scale_, params_.scale_step)) {
    const cv::Size ls(static_cast<int>(std::lround(ch.cols * s)), static_cast<int>(std::lround(ch.rows * s)));
    if (ls.width <= window_.width || ls.height <= window_.height) {
      break;
    }
    cv::Mat lc;
    cv::resize(ch, lc, ls, 0.0, 0.0, cv::INTER_AREA);
    const IntegralImages ii(lc);
    const double sx = static_cast<double>(ls.width) / ch.cols;
    const double sy = static_cast<double>(ls.height) / ch.rows;
    for (int y = 0; y + window_.height < ls.height; y += params_.stride) {
      for (int x = 0; x + window_.width < ls.width; x += params_.stride) {
        int passed = 0;
        double margin = 0.0;
        for (int k = 0; k < n; ++k) {
          margin = stage_score(cascade_, features_, stage_features_[static_cast<std::size_t>(k)], k, ii, {x, y},
            window_, min_std_, f) - cascade_.stages()[static_cast<std::size_t>(k)].threshold;
          if (margin < 0.0) {
            break;
          }
          ++passed;
        }
        if (passed >= min_passed && passed > 0) {
          boxes.push_back(Box{x / sx, y / sy, window_.width / sx, window_.height / sy});
          scores.push_back(passed + sigmoid(margin));
        }
      }
    }
  }
  const auto kept = non_maximum_suppression(boxes, scores, params_.nms_iou,
    static_cast<std::size_t>(params_.max_detections));
  std::vector<Detection> out;
  for (std::size_t k : kept) {
    out.push_back(Detection{0, params_.class_name, boxes[k], scores[k]});
  }
  return out;
}

std::vector<Detection> CascadeDetector::detect_and(const CascadeDetector & a, const CascadeDetector & b,
  const SceneRecord & scene, long long * stages_evaluated)
{
  if (a.params_.class_name != b.params_.class_name || a.window_ != b.window_ || a.max_scale_ != b.max_scale_ ||
    a.min_scale_ != b.min_scale_)
  {
    throw std::invalid_argument("CascadeDetector::detect_and: the cascades differ in class, window or pyramid");
  }
  const cv::Mat ca = channel(scene, a.modality_);
  const cv::Mat cb = channel(scene, b.modality_);
  const int na = a.cascade_.num_stages();
  const int nb = b.cascade_.num_stages();
  const int n = std::max(na, nb);
  const int min_passed = std::max(0, na + nb - 2 * a.params_.keep_last_stages);
  long long evaluated = 0;
  std::vector<Box> boxes;
  std::vector<double> scores;
  std::vector<float> fa(a.features_.size(), 0.0f);
  std::vector<float> fb(b.features_.size(), 0.0f);
  const cv::Size win = a.window_;
  for (double s : scales_between(a.max_scale_, a.min_scale_, a.params_.scale_step)) {
    const cv::Size ls(static_cast<int>(std::lround(ca.cols * s)), static_cast<int>(std::lround(ca.rows * s)));
    if (ls.width <= win.width || ls.height <= win.height) {
      break;
    }
    cv::Mat la, lb;
    cv::resize(ca, la, ls, 0.0, 0.0, cv::INTER_AREA);
    cv::resize(cb, lb, ls, 0.0, 0.0, cv::INTER_AREA);
    const IntegralImages ia(la);
    const IntegralImages ib(lb);
    const double sx = static_cast<double>(ls.width) / ca.cols;
    const double sy = static_cast<double>(ls.height) / ca.rows;
    for (int y = 0; y + win.height < ls.height; y += a.params_.stride) {
      for (int x = 0; x + win.width < ls.width; x += a.params_.stride) {
        int passed = 0;
        double margin = 0.0;
        bool rejected = false;
        for (int k = 0; k < n && !rejected; ++k) {
          for (int m = 0; m < 2 && !rejected; ++m) {
            const CascadeDetector & c = m == 0 ? a : b;
            if (k >= c.cascade_.num_stages()) {
              continue;
            }
            ++evaluated;
            margin = stage_score(c.cascade_, c.features_, c.stage_features_[static_cast<std::size_t>(k)], k,
              m == 0 ? ia : ib, {x, y}, win, c.min_std_, m == 0 ? fa : fb) -
              c.cascade_.stages()[static_cast<std::size_t>(k)].threshold;
            if (margin < 0.0) {
              rejected = true;
            } else {
              ++passed;
            }
          }
        }
        if (passed >= min_passed && passed > 0) {
          boxes.push_back(Box{x / sx, y / sy, win.width / sx, win.height / sy});
          scores.push_back(passed + sigmoid(margin));
        }
      }
    }
  }
  if (stages_evaluated != nullptr) {
    *stages_evaluated = evaluated;
  }
  const auto kept = non_maximum_suppression(boxes, scores, a.params_.nms_iou,
    static_cast<std::size_t>(a.params_.max_detections));
  std::vector<Detection> out;
  for (std::size_t k : kept) {
    out.push_back(Detection{0, a.params_.class_name, boxes[k], scores[k]});
  }
  return out;
}

std::vector<std::pair<std::string, std::vector<Detection>>> cascade_detections(
  const std::vector<SceneRecord> & train, const std::vector<SceneRecord> & test,
  const std::string & class_name, std::uint64_t seed)
{
  CascadeDetectorParams p;
  p.class_name = class_name;
  p.seed = seed;
  const CascadeDetector cd = CascadeDetector::train(train, CascadeModality::kDepth, p);
  p.seed = seed + 1;
  const CascadeDetector cr = CascadeDetector::train(train, CascadeModality::kReflectance, p);
  std::vector<std::pair<std::string, std::vector<Detection>>> out{
    {"cascade_depth", {}}, {"cascade_reflectance", {}}, {"cascade_combined", {}}};
  for (const auto & s : test) {
    for (auto d : cd.detect(s)) {
      d.image_id = s.id;
      out[0].second.push_back(d);
    }
    for (auto d : cr.detect(s)) {
      d.image_id = s.id;
      out[1].second.push_back(d);
    }
    for (auto d : CascadeDetector::detect_and(cd, cr, s)) {
      d.image_id = s.id;
      out[2].second.push_back(d);
    }
  }
  return out;
}

}  // namespace mantis::detection
