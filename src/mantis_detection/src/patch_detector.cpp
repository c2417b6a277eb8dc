#include "mantis_detection/patch_detector.hpp"

#include "mat_pool.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

namespace mantis::detection
{

void validate(const PatchDetectorParams & p)
{
  auto fail = [](const std::string & what) {
    throw std::invalid_argument("PatchDetectorParams." + what);
  };
  if (p.class_name.empty()) {
    fail("class_name is empty");
  }
  if (p.window.width < 8 || p.window.height < 8) {
    fail("window must be at least 8x8");
  }
  if (p.jitter_copies < 0 || p.negatives_per_image < 1 || p.hard_negative_rounds < 0 ||
    p.hard_negatives_per_image < 0 || p.max_mining_images < 0)
  {
    fail("jitter_copies/hard_negative_rounds/hard_negatives_per_image must be >= 0, negatives_per_image >= 1");
  }
  if (p.stride < 1) {
    fail("stride must be >= 1");
  }
  if (!(p.negative_max_iou >= 0.0 && p.negative_max_iou < 0.5)) {
    fail("negative_max_iou must be in [0, 0.5)");
  }
  if (!(p.border_overhang >= 0.0 && p.border_overhang <= 0.5)) {
    fail("border_overhang must be in [0, 0.5]");
  }
  if (p.truncation_copies < 0 || (p.truncation_copies > 0 && !(p.border_overhang > 0.0))) {
    fail("truncation_copies must be >= 0, and needs border_overhang > 0");
  }
  if (!(p.max_scale > 0.0) || !(p.min_scale > 0.0) || p.min_scale > p.max_scale || !(p.scale_step > 1.0)) {
    fail("scales: need 0 < min_scale <= max_scale and scale_step > 1");
  }
  if (!(p.nms_iou >= 0.0 && p.nms_iou < 1.0)) {
    fail("nms_iou must be in [0, 1)");
  }
  if (p.max_detections < 1) {
    fail("max_detections must be >= 1");
  }
  if (!(p.box_vote_iou >= 0.0 && p.box_vote_iou < 1.0) || !(p.box_vote_scale > 0.0)) {
    fail("box voting: need box_vote_iou in [0, 1) and box_vote_scale > 0");
  }
  for (std::size_t k = 0; k < p.cascade_stumps.size(); ++k) {
    if (p.cascade_stumps[k] < 1 || (k > 0 && p.cascade_stumps[k] <= p.cascade_stumps[k - 1])) {
      fail("cascade_stumps must be >= 1 and strictly increasing");
    }
  }
  if (!p.cascade_thresholds.empty() && p.cascade_thresholds.size() != p.cascade_stumps.size()) {
    fail("cascade_thresholds must be empty or hold one threshold per cascade_stumps checkpoint");
  }
  for (const double t : p.cascade_thresholds) {
    if (std::isnan(t)) {
      fail("cascade_thresholds must be numbers");
    }
  }
  if (!(p.cascade_keep > 0.0 && p.cascade_keep <= 1.0)) {
    fail("cascade_keep must be in (0, 1]");
  }
  if (p.use_no_return && !p.use_depth) {
    fail("use_no_return needs use_depth (the no-return channel is part of the 3-D variant)");
  }
  const auto & q = p.pruning;
  if (q.min_valid_fraction < 0.0 || q.min_valid_fraction > 1.0 || q.min_surface_fraction < 0.0 ||
    q.min_surface_fraction > 1.0 || !(q.surface_band > 0.0) || q.min_width > q.max_width ||
    q.min_height > q.max_height)
  {
    fail("pruning: fractions in [0, 1], surface_band > 0, min <= max sizes");
  }
  validate(p.boost);
  validate(p.dictionary);
}

namespace
{

/// The tests of PatchDetector::passes_pruning on a window's valid depth samples `v` (reordered)
/// out of `total` sampled pixels: enough valid samples, enough within surface_band of their
/// median, and a metric size at the median depth within the limits.
bool surface_and_size_pass(std::vector<float> & v, int total, const DepthPruningParams & q, cv::Size window,
  double scale, double fx, double fy)
{
  if (v.size() < q.min_valid_fraction * total || v.empty()) {
    return false;
  }
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double med = v[mid];
  int near = 0;
  for (float d : v) {
    near += std::abs(d - med) <= q.surface_band ? 1 : 0;
  }
  if (near < q.min_surface_fraction * total) {
    return false;
  }
  const double width = window.width / scale * med / fx;
  const double height = window.height / scale * med / fy;
  return width >= q.min_width && width <= q.max_width && height >= q.min_height &&
         height <= q.max_height;
}

/// Pixel rows of window top-left positions per band in detect().
constexpr int kBandRows = 48;
/// Windows that pass a cascade checkpoint go on in groups: a group ends where the next window (in
/// column order) starts more than this many window widths further right.
constexpr int kCascadeGroupGap = 1;

cv::Mat to_gray(const cv::Mat & image)
{
  if (image.type() == CV_8UC1) {
    return image;
  }
  if (image.type() == CV_8UC3) {
    cv::Mat g = detail::pooled();
    cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
    return g;
  }
  throw std::invalid_argument("PatchDetector: image must be CV_8UC1 or CV_8UC3");
}

/// What a detector reads of one image: the grey image, the fused depth (empty for the vision-only
/// variant) and the no-return mask (empty without use_no_return; possibly of a part of the image
/// only, whose top-left is `no_return_origin`).
struct DetectorImages
{
  cv::Mat gray;
  cv::Mat depth;
  cv::Mat no_return;
  cv::Point no_return_origin{0, 0};
};

/// A training or scored window as channel images, and the window's top-left in them.
struct WindowCrop
{
  ChannelImages channels;
  cv::Point window;
};

/// Crop of `box` scaled so that its width spans the canonical window, with `pad` pixels of
/// context on every side (the max filter's radius). The crop's columns left of image column
/// `left` or right of `right` (original pixels; the image's own borders, or a virtual border for
/// truncation copies) are cut off, so that -- as for a window hanging over a pyramid level's
/// border -- the patches there respond 0.
WindowCrop crop_window(const DetectorImages & im, const Box & box, cv::Size window, int pad, double left,
  double right)
{
  const cv::Mat & gray = im.gray;
  const double s = window.width / box.w;
  const double cy = box.y + box.h / 2.0;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << s, 0.0, pad - box.x * s,
    0.0, s, pad + window.height / 2.0 - cy * s);
  const cv::Size cs(window.width + 2 * pad, window.height + 2 * pad);
  // Crop column u shows image column box.x + (u - pad) / s.
  const double w = cs.width;
  const int c0 = static_cast<int>(std::clamp(std::ceil(pad + (left - box.x) * s - 1e-6), 0.0, w));
  const int c1 = static_cast<int>(std::clamp(std::floor(pad + (right - box.x) * s + 1e-6), 0.0, w));
  if (c1 - c0 < 1) {
    throw std::invalid_argument("PatchDetector: window lies outside the image");
  }
  const cv::Rect keep(c0, 0, c1 - c0, cs.height);
  cv::Mat g;
  cv::warpAffine(gray, g, m, cs, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::Mat d;
  if (!im.depth.empty()) {
    cv::warpAffine(im.depth, d, m, cs, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    d = d(keep);
  }
  cv::Mat r;
  if (!im.no_return.empty()) {
    cv::Mat mr = m.clone();  // from the mask's part of the image
    mr.at<double>(0, 2) += s * im.no_return_origin.x;
    mr.at<double>(1, 2) += s * im.no_return_origin.y;
    cv::warpAffine(im.no_return, r, mr, cs, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    r = r(keep);
  }
  return WindowCrop{compute_channels(g(keep), d, r), cv::Point(pad - c0, pad)};
}

/// crop_window within the image's own borders.
WindowCrop crop_window(const DetectorImages & im, const Box & box, cv::Size window, int pad)
{
  return crop_window(im, box, window, pad, 0.0, im.gray.cols);
}

void check_inputs(const cv::Mat & image, const cv::Mat & depth, const cv::Mat & scanner_depth,
  const PatchDetectorParams & p)
{
  if (image.empty()) {
    throw std::invalid_argument("PatchDetector: image is empty");
  }
  if (p.use_depth && (depth.type() != CV_32FC1 || depth.size() != image.size())) {
    throw std::invalid_argument(
      "PatchDetector: the 3-D variant needs a CV_32FC1 depth image of the image's size");
  }
  if (p.use_no_return && (scanner_depth.type() != CV_32FC1 || scanner_depth.size() != image.size())) {
    throw std::invalid_argument("PatchDetector: the no-return channel (use_no_return) needs the scanner depth "
      "(CV_32FC1 of the image's size)");
  }
}

/// The images detector `p` reads of one image (checked as check_inputs does); with `only`, the
/// no-return mask of just that part of the image (clipped to it).
DetectorImages detector_images(const cv::Mat & image, const cv::Mat & depth, const cv::Mat & scanner_depth,
  const PatchDetectorParams & p, std::optional<cv::Rect> only = std::nullopt)
{
  check_inputs(image, depth, scanner_depth, p);
  DetectorImages out{to_gray(image), p.use_depth ? depth : cv::Mat(), cv::Mat(), {0, 0}};
  if (p.use_no_return) {
    const cv::Rect r = only ? *only & cv::Rect(0, 0, image.cols, image.rows) : cv::Rect(0, 0, image.cols, image.rows);
    out.no_return = no_return_mask(r.area() > 0 ? scanner_depth(r) : scanner_depth);
    out.no_return_origin = r.area() > 0 ? r.tl() : cv::Point(0, 0);
  }
  return out;
}

/// Feature rows with the columns `keep`.
FeatureMatrix select_columns(const FeatureMatrix & x, const std::vector<int> & keep)
{
  FeatureMatrix out;
  out.rows = x.rows;
  out.cols = static_cast<int>(keep.size());
  out.data.resize(static_cast<std::size_t>(out.rows) * keep.size());
  for (int i = 0; i < x.rows; ++i) {
    for (std::size_t k = 0; k < keep.size(); ++k) {
      out.row(i)[k] = x.row(i)[keep[k]];
    }
  }
  return out;
}

void append_features(FeatureMatrix & x, const WindowCrop & crop, const PatchDictionary & dict)
{
  x.cols = static_cast<int>(dict.entries.size());
  x.data.resize(x.data.size() + dict.entries.size());
  const auto maps = response_maps(crop.channels, dict);
  sample_features(maps, dict, crop.window, x.data.data() + static_cast<std::size_t>(x.rows) * dict.entries.size());
  ++x.rows;
}

/// The smallest positive finite float t with pred(t) (pred monotone: false then true), or NaN when
/// pred holds for none.
template<class Pred>
float first_float_where(const Pred & pred)
{
  // Positive floats are ordered as their bit patterns.
  std::uint32_t lo = 1u;
  std::uint32_t hi = 0x7f7fffffu;  // largest finite float
  auto at = [](std::uint32_t bits) {
      float f = 0.0f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    };
  if (!pred(at(hi))) {
    return std::numeric_limits<float>::quiet_NaN();
  }
  while (lo < hi) {
    const std::uint32_t mid = lo + (hi - lo) / 2;
    if (pred(at(mid))) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return at(lo);
}

/// Decides most windows of one pyramid level (at even positions) as PatchDetector::passes_pruning
/// would, from per-level tables. passes_pruning samples every second pixel from the window's
/// top-left, so for even top-lefts its samples are the even-even pixels of the window. Its size
/// test is monotonic in the median depth m (width = window.width / scale * m / fx, the same for
/// height): it holds exactly for m in [t_lo, t_hi], two floats found once per level by bisection
/// over the same expressions. The median (the sample of rank n / 2 of the n valid samples) is at
/// least t_lo iff at most n / 2 samples are under t_lo, and at most t_hi iff more than n / 2 are
/// at or under t_hi: counts read from integral images of those indicators, as the count of valid
/// samples. When the size test holds and the window's valid samples span at most surface_band
/// (min / max filters), every sample is near the median and the surface test is the valid count.
/// Only the remaining windows (size test passed, depth range wider than the band) need
/// passes_pruning itself: the prefilter saves time and never changes a result. Windows that hang
/// over the left or right border by up to `overhang` pixels (even) are decided too: the tables
/// have overhang / 2 columns without samples on either side, and the fractions are of the samples
/// inside the image, as passes_pruning counts them.
class PruningPrefilter
{
public:
  PruningPrefilter(const cv::Mat & depth, cv::Size window, const DepthPruningParams & q, double scale,
    double fx, double fy, int overhang)
  : q_(q), window_(window), scale_(scale), fx_(fx), fy_(fy), cw_((window.width + 1) / 2), ch_((window.height + 1) / 2),
    pad_(overhang / 2), image_columns_((depth.cols + 1) / 2)
  {
    // The expressions of passes_pruning.
    const auto width = [&](double m) {return window.width / scale * m / fx;};
    const auto height = [&](double m) {return window.height / scale * m / fy;};
    t_lo_ = first_float_where([&](float m) {return width(m) >= q.min_width && height(m) >= q.min_height;});
    const float above_hi = first_float_where([&](float m) {return width(m) > q.max_width || height(m) > q.max_height;});
    // t_hi: the float just under the first one above the range (none above: every float).
    t_hi_ = std::isnan(above_hi) ? std::numeric_limits<float>::max() :
      std::nextafter(above_hi, 0.0f);
    sizes_possible_ = !std::isnan(t_lo_) && !(above_hi <= t_lo_);
    const cv::Size gs(image_columns_ + 2 * pad_, (depth.rows + 1) / 2);
    cv::Mat valid = detail::pooled(gs, CV_8U);
    cv::Mat under_lo = detail::pooled(gs, CV_8U);
    cv::Mat upto_hi = detail::pooled(gs, CV_8U);
    cv::Mat lo = detail::pooled(gs, CV_32F);
    cv::Mat hi = detail::pooled(gs, CV_32F);
    samples_ = detail::pooled(gs, CV_32F);
    for (cv::Mat * m : {&count_, &under_lo_, &upto_hi_, &min_, &max_}) {
      *m = detail::pooled();
    }
    const float t_lo = sizes_possible_ ? t_lo_ : 0.0f;
    for (int j = 0; j < gs.height; ++j) {
      const float * row = depth.ptr<float>(2 * j);
      auto * v = valid.ptr<std::uint8_t>(j);
      auto * ul = under_lo.ptr<std::uint8_t>(j);
      auto * uh = upto_hi.ptr<std::uint8_t>(j);
      float * a = lo.ptr<float>(j);
      float * b = hi.ptr<float>(j);
      float * smp = samples_.ptr<float>(j);
      for (int i = 0; i < gs.width; ++i) {
        const int c = i - pad_;  // sample column in the image
        const float d = c >= 0 && c < image_columns_ ? row[2 * c] : std::numeric_limits<float>::quiet_NaN();
        const bool ok = std::isfinite(d) && d > 0.0f;
        smp[i] = ok ? d : std::numeric_limits<float>::quiet_NaN();
        v[i] = ok ? 1 : 0;
        ul[i] = ok && d < t_lo ? 1 : 0;
        uh[i] = ok && d <= t_hi_ ? 1 : 0;
        a[i] = ok ? d : std::numeric_limits<float>::max();
        b[i] = ok ? d : -std::numeric_limits<float>::max();
      }
    }
    build_bins(gs);
    cv::integral(valid, count_, CV_32S);
    cv::integral(under_lo, under_lo_, CV_32S);
    cv::integral(upto_hi, upto_hi_, CV_32S);
    const cv::Mat k = cv::Mat::ones(ch_, cw_, CV_8U);
    cv::erode(lo, min_, k, cv::Point(0, 0));
    cv::dilate(hi, max_, k, cv::Point(0, 0));
  }

  /// Depth bins of width surface_band / 8 over the samples' range (edges as floats, strictly
  /// increasing) and each sample's bin, found by comparison with the edges.
  void build_bins(cv::Size gs)
  {
    float dmin = std::numeric_limits<float>::max();
    float dmax = -std::numeric_limits<float>::max();
    for (int j = 0; j < gs.height; ++j) {
      const float * smp = samples_.ptr<float>(j);
      for (int i = 0; i < gs.width; ++i) {
        if (!std::isnan(smp[i])) {
          dmin = std::min(dmin, smp[i]);
          dmax = std::max(dmax, smp[i]);
        }
      }
    }
    bins_ = detail::pooled(gs, CV_16S);
    edges_.clear();
    const double w = q_.surface_band / 8.0;
    if (!(dmin <= dmax) || !((dmax - dmin) / w < 30000.0)) {
      // No valid sample, or too many bins for 16 bits: every sample in one bin (the histogram
      // then decides nothing and the exact path does).
      edges_ = {-std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
    } else {
      for (int k = 0;; ++k) {
        const float e = static_cast<float>(dmin + k * w);
        if (!edges_.empty() && !(e > edges_.back())) {
          edges_.push_back(std::nextafter(edges_.back(), std::numeric_limits<float>::max()));
        } else {
          edges_.push_back(e);
        }
        if (edges_.back() > dmax) {
          break;
        }
      }
    }
    const int nb = static_cast<int>(edges_.size()) - 1;
    for (int j = 0; j < gs.height; ++j) {
      const float * smp = samples_.ptr<float>(j);
      auto * b = bins_.ptr<std::int16_t>(j);
      for (int i = 0; i < gs.width; ++i) {
        const float d = smp[i];
        if (std::isnan(d)) {
          b[i] = -1;
          continue;
        }
        int k = nb == 1 ? 0 : std::clamp(static_cast<int>((d - dmin) / w), 0, nb - 1);
        while (k > 0 && d < edges_[static_cast<std::size_t>(k)]) {
          --k;
        }
        while (k + 1 < nb && d >= edges_[static_cast<std::size_t>(k) + 1]) {
          ++k;
        }
        b[i] = static_cast<std::int16_t>(k);
      }
    }
  }

  enum class Verdict { kFails, kPasses, kUndecided };

  /// What passes_pruning would say of the window with top-left (x, y) (both even, inside the
  /// level or over its side by at most the overhang), where the tables decide it; kUndecided
  /// otherwise (passes_pruning must look).
  Verdict verdict(int x, int y) const
  {
    const int i = x / 2 + pad_;
    const int j = y / 2;
    const auto box_sum = [&](const cv::Mat & s) {
        return s.at<int>(j + ch_, i + cw_) - s.at<int>(j, i + cw_) - s.at<int>(j + ch_, i) + s.at<int>(j, i);
      };
    const int n = box_sum(count_);
    const std::size_t valid = static_cast<std::size_t>(n);
    const int total = samples_inside(x);
    if (valid < q_.min_valid_fraction * total || valid == 0 || !sizes_possible_) {
      return Verdict::kFails;
    }
    const int mid = n / 2;  // rank of the median
    if (box_sum(under_lo_) > mid || box_sum(upto_hi_) < mid + 1) {
      return Verdict::kFails;  // median under t_lo or above t_hi: the size test fails
    }
    // |d - median| <= dmax - dmin for every valid sample (exact in double for float samples).
    const double dmin = min_.at<float>(j, i);
    const double dmax = max_.at<float>(j, i);
    if (dmax - dmin <= q_.surface_band) {
      return valid < q_.min_surface_fraction * total ? Verdict::kFails : Verdict::kPasses;
    }
    return Verdict::kUndecided;
  }

  /// Per-thread state of passes(): a histogram of the current window's valid samples over the
  /// level's depth bins, kept from one window of a row of windows to the next (a step of two
  /// pixels moves one column of samples out and one in), and scratch for the exact path.
  struct WindowState
  {
    std::vector<int> hist;
    int i = -1;  ///< sample column and row of the window's top-left (-1: none yet)
    int j = -1;
    int n = 0;       ///< valid samples
    int m = 0;       ///< bin of the median (the sample of rank n / 2)
    int below = 0;   ///< samples in the bins under m
    std::vector<float> v;
  };

  /// passes_pruning for a window the verdict left undecided (top-left (x, y) as for verdict):
  /// its valid-fraction and size tests hold (verdict), the surface test remains -- at least
  /// min_surface_fraction of the samples within surface_band of the median. From the window's
  /// histogram over depth bins (width surface_band / 8): the median's bin bounds the
  /// median, so bins wholly within the band of every value of that bin count surely, bins wholly
  /// outside surely not; only when the bins between leave the test open are the samples gathered
  /// and the test computed as passes_pruning computes it. The same answer either way.
  bool passes(int x, int y, WindowState & st) const
  {
    const int i = x / 2 + pad_;
    const int j = y / 2;
    if (st.hist.size() != edges_.size()) {
      st.hist.assign(edges_.size(), 0);
      st.i = -1;
    }
    int * hist = st.hist.data();
    auto add = [&](int k, int delta) {
        hist[k] += delta;
        st.n += delta;
        if (k < st.m) {
          st.below += delta;
        }
      };
    if (st.j == j && st.i >= 0 && st.i <= i && i - st.i < cw_) {
      for (; st.i < i; ++st.i) {
        for (int r = j; r < j + ch_; ++r) {
          const std::int16_t * br = bins_.ptr<std::int16_t>(r);
          if (br[st.i] >= 0) {
            add(br[st.i], -1);
          }
          if (br[st.i + cw_] >= 0) {
            add(br[st.i + cw_], 1);
          }
        }
      }
    } else {
      std::fill(st.hist.begin(), st.hist.end(), 0);
      st.n = 0;
      st.m = 0;
      st.below = 0;
      for (int r = j; r < j + ch_; ++r) {
        const std::int16_t * br = bins_.ptr<std::int16_t>(r);
        for (int c = i; c < i + cw_; ++c) {
          if (br[c] >= 0) {
            add(br[c], 1);
          }
        }
      }
      st.i = i;
      st.j = j;
    }
    const int total = samples_inside(x);
    if (st.n == 0) {
      return false;
    }
    const int mid = st.n / 2;
    while (st.below > mid) {
      --st.m;
      st.below -= hist[st.m];
    }
    while (st.below + hist[st.m] <= mid) {
      st.below += hist[st.m];
      ++st.m;
    }
    // The median lies in [e(m), e(m + 1)); a sample of bin k in [e(k), e(k + 1)). Margins of
    // 1e-6 m cover the rounding of |d - median| (far below it for depths of metres).
    const int nb = static_cast<int>(edges_.size()) - 1;
    const double band = q_.surface_band;
    const double mlo = edges_[static_cast<std::size_t>(st.m)];
    const double mhi = edges_[static_cast<std::size_t>(st.m) + 1];
    int sure = 0;
    int maybe = 0;
    for (int k = st.m; k >= 0; --k) {
      const double klo = edges_[static_cast<std::size_t>(k)];
      const double khi = edges_[static_cast<std::size_t>(k) + 1];
      if (k < st.m && mlo - khi >= band + kMargin) {
        break;  // this bin and every one under it: every sample farther than the band
      }
      (mhi - klo <= band - kMargin ? sure : maybe) += hist[k];
    }
    for (int k = st.m + 1; k < nb; ++k) {
      const double klo = edges_[static_cast<std::size_t>(k)];
      const double khi = edges_[static_cast<std::size_t>(k) + 1];
      if (klo - mhi >= band + kMargin) {
        break;
      }
      (khi - mlo <= band - kMargin ? sure : maybe) += hist[k];
    }
    const double need = q_.min_surface_fraction * total;
    if (sure + maybe < need) {
      return false;
    }
    if (sure >= need) {
      return true;
    }
    return exact(i, j, total, st.v);
  }

private:
  static constexpr double kMargin = 1e-6;

  /// Samples of the window with top-left column x (even) inside the image: passes_pruning's total.
  int samples_inside(int x) const
  {
    const int c0 = x / 2;
    return ch_ * (std::min(image_columns_, c0 + cw_) - std::max(0, c0));
  }

  /// passes_pruning's own computation on the window's samples (same samples, same order of
  /// tests, same expressions).
  bool exact(int i, int j, int total, std::vector<float> & v) const
  {
    v.clear();
    for (int r = j; r < j + ch_; ++r) {
      const float * row = samples_.ptr<float>(r);
      for (int c = i; c < i + cw_; ++c) {
        if (!std::isnan(row[c])) {
          v.push_back(row[c]);
        }
      }
    }
    return surface_and_size_pass(v, total, q_, window_, scale_, fx_, fy_);
  }

  DepthPruningParams q_;
  cv::Size window_;
  double scale_, fx_, fy_;
  int cw_, ch_;
  int pad_;            ///< columns without samples on either side (the overhang)
  int image_columns_;  ///< sample columns inside the image
  cv::Mat samples_;  ///< depth at the even-even pixels (column i + pad_ = image column 2 i), NaN where
                     ///< passes_pruning finds no valid depth
  cv::Mat bins_;     ///< CV_16S: depth bin of each sample (-1: none), bin k = [edges_[k], edges_[k + 1])
  std::vector<float> edges_;
  float t_lo_ = 0.0f;
  float t_hi_ = 0.0f;
  bool sizes_possible_ = false;
  cv::Mat count_, under_lo_, upto_hi_, min_, max_;
};

double max_iou(const Box & b, const std::vector<Box> & objects)
{
  double m = 0.0;
  for (const auto & o : objects) {
    m = std::max(m, iou(b, o));
  }
  return m;
}

}  // namespace

std::vector<double> pyramid_scales(const PatchDetectorParams & p)
{
  const double ls = std::log(p.scale_step);
  const int first = static_cast<int>(std::ceil(-std::log(p.max_scale) / ls - 0.5 - 1e-9));
  const int last = std::max(first, static_cast<int>(std::floor(-std::log(p.min_scale) / ls + 0.5 + 1e-9)));
  std::vector<double> s;
  for (int k = first; k <= last; ++k) {
    s.push_back(std::pow(p.scale_step, -k));
  }
  return s;
}

/// One pyramid level of the cached image pair: the resized images, and (when a detector first
/// scores windows there) their channel images and preparations.
struct PyramidCache::Level
{
  std::mutex mutex;
  cv::Mat gray;   ///< empty until the first detector resizes the level
  cv::Mat depth;
  cv::Mat no_return;
  std::unique_ptr<ChannelCache> channels;
};

struct PyramidCache::Impl
{
  std::mutex mutex;
  const void * image = nullptr;  ///< the pair the cache is bound to (first use)
  const void * depth = nullptr;
  const void * scanner_depth = nullptr;
  cv::Size size;
  cv::Mat no_return;  ///< no_return_mask of the scanner depth, when a detector first needs it
  std::map<std::tuple<int, int, bool>, std::unique_ptr<Level>> levels;  ///< (width, height, depth)

  /// Binds the cache to the image (first use) or checks that it is the bound one; returns the
  /// no-return mask when `scanner` is given (computed once).
  cv::Mat bind(const cv::Mat & img, const cv::Mat & dep, const cv::Mat & scanner)
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (image == nullptr) {
      image = img.data;
      size = img.size();
    } else if (image != img.data || size != img.size() || (!dep.empty() && depth != nullptr && depth != dep.data) ||
      (!scanner.empty() && scanner_depth != nullptr && scanner_depth != scanner.data))
    {
      throw std::invalid_argument("PatchDetector::detect: the PyramidCache holds the levels of another image; "
        "use one cache per image");
    }
    if (depth == nullptr) {
      depth = dep.data;
    }
    if (scanner.empty()) {
      return cv::Mat();
    }
    if (scanner_depth == nullptr) {
      scanner_depth = scanner.data;
      no_return = no_return_mask(scanner);
    }
    return no_return;
  }

  /// The level of `size` (created empty on first use); one thread at a time works on a level.
  Level & level(cv::Size level_size, bool with_depth)
  {
    const std::lock_guard<std::mutex> lock(mutex);
    auto & l = levels[{level_size.width, level_size.height, with_depth}];
    if (!l) {
      l = std::make_unique<Level>();
    }
    return *l;
  }
};

PyramidCache::PyramidCache()
: impl_(std::make_unique<Impl>())
{
}

PyramidCache::~PyramidCache() = default;

namespace
{

/// The stages of a detector's boosted sum: stage k adds stumps [ends[k - 1], ends[k]) and reads
/// the dictionary entries no earlier stage reads; after every stage but the last, windows at or
/// below its threshold are dropped (PatchDetectorParams::cascade_stumps). Without a cascade, one
/// stage of every stump and entry.
struct Stages
{
  std::vector<std::size_t> ends;
  std::vector<double> thresholds;              ///< one per stage but the last
  std::vector<PatchDictionary> entries;        ///< per stage
  std::vector<std::vector<int>> features;      ///< per stage: the classifier feature of each entry
};

Stages stages_of(const PatchDetector & det)
{
  const PatchDetectorParams & p = det.params();
  const auto & stumps = det.classifier().stumps();
  Stages st;
  if (p.cascade_thresholds.size() == p.cascade_stumps.size()) {
    for (std::size_t k = 0; k < p.cascade_stumps.size(); ++k) {
      if (static_cast<std::size_t>(p.cascade_stumps[k]) < stumps.size()) {  // a later checkpoint cuts nothing
        st.ends.push_back(static_cast<std::size_t>(p.cascade_stumps[k]));
        st.thresholds.push_back(p.cascade_thresholds[k]);
      }
    }
  }
  st.ends.push_back(stumps.size());
  const std::size_t features = det.dictionary().entries.size();
  std::vector<int> stage_of(features, -1);
  std::size_t k = 0;
  for (std::size_t s = 0; s < st.ends.size(); ++s) {
    for (; k < st.ends[s]; ++k) {
      auto & f = stage_of[static_cast<std::size_t>(stumps[k].feature)];
      f = f < 0 ? static_cast<int>(s) : f;
    }
  }
  st.features.resize(st.ends.size());
  for (std::size_t f = 0; f < features; ++f) {
    if (stage_of[f] >= 0) {  // an entry no stump reads (none after training) is never computed
      st.features[static_cast<std::size_t>(stage_of[f])].push_back(static_cast<int>(f));
    }
  }
  for (const auto & f : st.features) {
    st.entries.push_back(select_entries(det.dictionary(), f));
  }
  return st;
}

/// PatchDetector::detect on the pyramid level of scale `s`: the windows above the score threshold
/// (boxes in original pixels, scores) and the level's counts.
void detect_level(const PatchDetector & det, const DetectorImages & im, double s, double fx, double fy,
  const Stages & stages, PyramidCache::Level & level, std::vector<Box> & boxes,
  std::vector<double> & scores, DetectionStats & st)
{
  const cv::Mat & gray = im.gray;
  const PatchDetectorParams & p = det.params();
  const bool pruning = p.use_depth && p.pruning.enabled;
  const cv::Size win = p.window;
  const cv::Size ls(static_cast<int>(std::lround(gray.cols * s)), static_cast<int>(std::lround(gray.rows * s)));
  const double sx = static_cast<double>(ls.width) / gray.cols;
  const double sy = static_cast<double>(ls.height) / gray.rows;
  // The level is this detector's while it works on it (another detect call on the same cache
  // waits); the first to come resizes the images and, below, prepares the channels.
  const std::lock_guard<std::mutex> level_lock(level.mutex);
  if (level.gray.empty()) {
    level.gray = detail::pooled();
    cv::resize(gray, level.gray, ls, 0.0, 0.0, cv::INTER_LINEAR);
    if (p.use_depth) {
      level.depth = detail::pooled();
      cv::resize(im.depth, level.depth, ls, 0.0, 0.0, cv::INTER_NEAREST);
    }
  }
  // The no-return mask when the first detector on the level that reads it comes (the level's
  // other images and preparations are shared with the detectors that do not).
  if (p.use_no_return && level.no_return.empty()) {
    level.no_return = detail::pooled();
    cv::resize(im.no_return, level.no_return, ls, 0.0, 0.0, cv::INTER_LINEAR);
    if (level.channels) {
      level.channels->add_no_return(level.no_return);
    }
  }
  const cv::Mat & lg = level.gray;
  const cv::Mat & ld = level.depth;
  // Candidate pruning first (rows of window positions in parallel, collected in order):
  // response maps are computed only for levels with a candidate, and only over the region the
  // surviving candidates read.
  // Window columns from -overhang to ls.width - win.width + overhang (a multiple of the stride, so
  // the positions stay on the stride grid).
  const int overhang = static_cast<int>(p.border_overhang * win.width) / p.stride * p.stride;
  const int x_first = -overhang;
  const int nx = (ls.width - win.width + 2 * overhang) / p.stride + 1;
  const int ny = (ls.height - win.height) / p.stride + 1;
  std::vector<std::vector<cv::Point>> row_candidates(static_cast<std::size_t>(ny));
  std::optional<PruningPrefilter> prefilter;
  if (pruning && p.stride % 2 == 0) {
    prefilter.emplace(ld, win, p.pruning, sx, fx, fy, overhang);
  }
  cv::parallel_for_(cv::Range(0, ny), [&](const cv::Range & rows) {
      PruningPrefilter::WindowState window_state;
      for (int j = rows.start; j < rows.end; ++j) {
        const int y = j * p.stride;
        auto & out = row_candidates[static_cast<std::size_t>(j)];
        for (int i = 0; i < nx; ++i) {
          const int x = x_first + i * p.stride;
          const PruningPrefilter::Verdict v = prefilter ? prefilter->verdict(x, y) :
            PruningPrefilter::Verdict::kUndecided;
          if (!pruning || v == PruningPrefilter::Verdict::kPasses ||
            (v == PruningPrefilter::Verdict::kUndecided &&
            (prefilter ? prefilter->passes(x, y, window_state) :
            det.passes_pruning(ld, cv::Rect(x, y, win.width, win.height), sx, fx, fy))))
          {
            out.emplace_back(x, y);
          }
        }
      }
    });
  // Per-thread buffers that keep their memory from level to level and call to call.
  thread_local std::vector<cv::Point> candidates;
  thread_local std::vector<double> level_scores;
  thread_local std::vector<float> feats;
  candidates.clear();
  for (const auto & r : row_candidates) {
    candidates.insert(candidates.end(), r.begin(), r.end());
  }
  st.windows += static_cast<long long>(nx) * ny;
  st.pruned += static_cast<long long>(nx) * ny - static_cast<long long>(candidates.size());
  if (candidates.empty()) {
    return;
  }
  if (!level.channels) {
    level.channels = std::make_unique<ChannelCache>(compute_channels(lg, ld, level.no_return));
  }
  const auto & stumps = det.classifier().stumps();
  std::vector<std::unique_ptr<const ResponseEngine>> engines;
  for (const auto & e : stages.entries) {
    engines.push_back(std::make_unique<const ResponseEngine>(*level.channels, e));
  }
  thread_local std::vector<float> band_feats;   // every feature of the band's windows, column-major
  thread_local std::vector<std::size_t> alive;  // the band's windows still in the sum
  thread_local std::vector<cv::Point> group_windows;
  // Row bands of candidates: each band's response maps cover only the rows its windows read,
  // so the temporary maps stay small and in cache.
  level_scores.assign(candidates.size(), 0.0);
  const std::size_t features = det.dictionary().entries.size();
  std::size_t begin = 0;
  while (begin < candidates.size()) {
    const int band = candidates[begin].y / kBandRows;
    std::size_t end = begin;
    while (end < candidates.size() && candidates[end].y / kBandRows == band) {
      ++end;
    }
    const std::size_t n = end - begin;
    band_feats.resize(n * features);
    double * out = level_scores.data() + begin;
    alive.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      alive[i] = i;
    }
    for (std::size_t stage = 0; stage < stages.ends.size() && !alive.empty(); ++stage) {
      // This stage's entries on the windows alive, in groups of nearby columns after the first
      // stage (the windows that pass a checkpoint are few and scattered: their maps cover the
      // groups, not the band between them); scattered into the band's feature columns.
      const auto & stage_features = stages.features[stage];
      std::size_t g0 = 0;
      while (g0 < alive.size() && !stage_features.empty()) {
        std::size_t g1 = stage == 0 ? alive.size() : g0 + 1;
        while (g1 < alive.size() &&
          candidates[begin + alive[g1]].x - candidates[begin + alive[g1 - 1]].x <= kCascadeGroupGap * win.width)
        {
          ++g1;
        }
        const std::size_t m = g1 - g0;
        group_windows.clear();
        for (std::size_t j = g0; j < g1; ++j) {
          group_windows.push_back(candidates[begin + alive[j]]);
        }
        engines[stage]->window_features(group_windows.data(), m, feats);
        for (std::size_t c = 0; c < stage_features.size(); ++c) {
          float * to = band_feats.data() + static_cast<std::size_t>(stage_features[c]) * n;
          const float * from = feats.data() + c * m;
          for (std::size_t j = 0; j < m; ++j) {
            to[alive[g0 + j]] = from[j];
          }
        }
        g0 = g1;
      }
      // Boosted sums, stump by stump (per window the same additions in the same order as
      // BoostedClassifier::score).
      for (std::size_t k = stage == 0 ? 0 : stages.ends[stage - 1]; k < stages.ends[stage]; ++k) {
        const Stump & stump = stumps[k];
        const float * col = band_feats.data() + static_cast<std::size_t>(stump.feature) * n;
        if (stage == 0) {
          for (std::size_t i = 0; i < n; ++i) {
            out[i] += stump.output(col[i]);
          }
        } else {
          for (const std::size_t i : alive) {
            out[i] += stump.output(col[i]);
          }
        }
      }
      if (stage + 1 == stages.ends.size()) {
        break;
      }
      // The checkpoint; the windows that pass, in column order for the grouping.
      std::size_t kept = 0;
      for (const std::size_t i : alive) {
        if (out[i] > stages.thresholds[stage]) {
          alive[kept++] = i;
        } else {
          out[i] = -std::numeric_limits<double>::infinity();
        }
      }
      st.cascade_rejected += static_cast<long long>(alive.size() - kept);
      alive.resize(kept);
      std::stable_sort(alive.begin(), alive.end(), [&](std::size_t a, std::size_t b) {
          return candidates[begin + a].x < candidates[begin + b].x;
        });
    }
    begin = end;
  }
  st.scored += static_cast<long long>(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const cv::Point & c = candidates[i];
    const double sc = level_scores[i];
    if (sc > p.score_threshold) {
      boxes.push_back(Box{c.x / sx, c.y / sy, win.width / sx, win.height / sy});
      scores.push_back(sc);
    }
  }
}

}  // namespace

bool PatchDetector::passes_pruning(const cv::Mat & depth, cv::Rect window, double scale, double fx,
  double fy) const
{
  if (!params_.use_depth || !params_.pruning.enabled) {
    return true;
  }
  const auto & q = params_.pruning;
  const cv::Rect r = window & cv::Rect(0, 0, depth.cols, depth.rows);
  if (r.area() <= 0) {
    return false;
  }
  // Every second pixel in each direction is enough for the statistics.
  std::vector<float> v;
  v.reserve(static_cast<std::size_t>(r.area() / 4 + 1));
  int total = 0;
  for (int y = r.y; y < r.y + r.height; y += 2) {
    const float * row = depth.ptr<float>(y);
    for (int x = r.x; x < r.x + r.width; x += 2) {
      ++total;
      if (std::isfinite(row[x]) && row[x] > 0.0f) {
        v.push_back(row[x]);
      }
    }
  }
  return surface_and_size_pass(v, total, q, window.size(), scale, fx, fy);
}

PatchDetector PatchDetector::train(const std::vector<TrainingImage> & images,
  const PatchDetectorParams & params_in, TrainingReport * report)
{
  PatchDetectorParams params = params_in;
  params.dictionary.channels = {Channel::kIntensity, Channel::kGradient};
  if (params.use_depth) {
    params.dictionary.channels.push_back(Channel::kDepth);
  }
  if (params.use_no_return) {
    params.dictionary.channels.push_back(Channel::kNoReturn);
  }
  validate(params);
  if (images.empty()) {
    throw std::invalid_argument("PatchDetector::train: no training images");
  }
  const bool pruning = params.use_depth && params.pruning.enabled;
  std::vector<DetectorImages> ims;
  for (std::size_t i = 0; i < images.size(); ++i) {
    ims.push_back(detector_images(images[i].image, images[i].depth, images[i].scanner_depth, params));
    if (pruning && (!(images[i].fx > 0.0) || !(images[i].fy > 0.0))) {
      throw std::invalid_argument("PatchDetector::train: training image " + std::to_string(i) +
        " lacks focal lengths fx, fy (needed for depth pruning)");
    }
  }
  std::mt19937_64 rng(params.seed);
  auto uni = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const int pad = kNeighbourhoodRadius;
  const cv::Size win = params.window;
  PatchDetector det;
  det.params_ = params;
  // No cascade while training (hard-negative mining scores every window); its thresholds are set
  // at the end.
  det.params_.cascade_thresholds.clear();
  TrainingReport rep;

  // Positive windows (with jitter, and the truncation copies), and the dictionary's windows: the
  // whole windows of the positives, the image's borders extended by replication.
  constexpr double kNoBorder = std::numeric_limits<double>::infinity();
  std::vector<WindowCrop> pos_crops;
  std::vector<ChannelImages> dict_windows;
  const cv::Rect inner(pad, pad, win.width, win.height);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const DetectorImages & im = ims[i];
    const auto add = [&](const Box & b) {
        pos_crops.push_back(crop_window(im, b, win, pad));
        // Cropped again without the borders only where the image's border cut the crop.
        const WindowCrop & cut = pos_crops.back();
        const bool whole = cut.window == inner.tl() && cut.channels.intensity.cols == win.width + 2 * pad;
        const ChannelImages c = whole ? cut.channels :
          crop_window(im, b, win, pad, -kNoBorder, kNoBorder).channels;
        ChannelImages w;
        w.intensity = c.intensity(inner).clone();
        w.gradient = c.gradient(inner).clone();
        if (!c.depth.empty()) {
          w.depth = c.depth(inner).clone();
        }
        if (!c.no_return.empty()) {
          w.no_return = c.no_return(inner).clone();
        }
        dict_windows.push_back(std::move(w));
      };
    for (const auto & b : images[i].objects) {
      if (!(b.w > 0.0) || !(b.h > 0.0)) {
        throw std::invalid_argument("PatchDetector::train: empty object box in image " + std::to_string(i));
      }
      add(b);
      for (int j = 0; j < params.jitter_copies; ++j) {
        const double s = uni(0.95, 1.05);
        add(Box{b.x + uni(-0.06, 0.06) * b.w, b.y + uni(-0.06, 0.06) * b.h, b.w * s, b.h * s});
      }
    }
  }
  if (pos_crops.empty()) {
    throw std::invalid_argument("PatchDetector::train: the training images hold no object boxes");
  }
  // Truncation copies: each object's window with a virtual image border through it.
  for (std::size_t i = 0; i < images.size(); ++i) {
    for (const auto & b : images[i].objects) {
      for (int j = 0; j < params.truncation_copies; ++j) {
        const double cut = uni(params.border_overhang / 4.0, params.border_overhang) * b.w;
        const bool left = uni(0.0, 1.0) < 0.5;
        const double cols = ims[i].gray.cols;
        pos_crops.push_back(crop_window(ims[i], b, win, pad,
          left ? std::max(0.0, b.x + cut) : 0.0, left ? cols : std::min(cols, b.x + b.w - cut)));
      }
    }
  }
  det.dict_ = build_dictionary(dict_windows, win, params.dictionary);
  rep.initial_patches = static_cast<int>(det.dict_.entries.size());

  FeatureMatrix x;
  std::vector<int> y;
  for (const auto & c : pos_crops) {
    append_features(x, c, det.dict_);
    y.push_back(1);
  }
  rep.positives = static_cast<int>(pos_crops.size());

  // A negative overlaps no object by more than negative_max_iou, no ignored box by more than 0.3.
  const auto may_be_negative = [&params](const Box & b, const TrainingImage & image) {
      return max_iou(b, image.objects) <= params.negative_max_iou && max_iou(b, image.ignore) <= 0.3;
    };

  // Random negatives away from the objects (and, for the 3-D variant, among the candidates that
  // survive pruning: the classifier never sees the others).
  const auto scales = pyramid_scales(params);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const int w = ims[i].gray.cols;
    const int h = ims[i].gray.rows;
    int added = 0;
    for (int tries = 0; tries < 50 * params.negatives_per_image && added < params.negatives_per_image; ++tries) {
      const double s = scales[static_cast<std::size_t>(uni(0.0, static_cast<double>(scales.size()) - 1e-9))];
      const double bw = win.width / s;
      const double bh = win.height / s;
      if (bw > w || bh > h) {
        continue;
      }
      const Box b{uni(0.0, w - bw), uni(0.0, h - bh), bw, bh};
      if (!may_be_negative(b, images[i])) {
        continue;
      }
      if (pruning && !det.passes_pruning(images[i].depth,
          cv::Rect(static_cast<int>(b.x), static_cast<int>(b.y), static_cast<int>(bw), static_cast<int>(bh)),
          1.0, images[i].fx, images[i].fy))
      {
        continue;
      }
      append_features(x, crop_window(ims[i], b, win, pad), det.dict_);
      y.push_back(-1);
      ++added;
    }
    rep.negatives += added;
  }
  if (rep.negatives == 0) {
    throw std::invalid_argument("PatchDetector::train: no negative window could be drawn");
  }

  auto train_and_trim = [&]() {
    det.classifier_.train(x, y, params.boost);
    const auto used = det.classifier_.used_features();
    std::vector<int> old_to_new(static_cast<std::size_t>(x.cols), -1);
    for (std::size_t k = 0; k < used.size(); ++k) {
      old_to_new[static_cast<std::size_t>(used[k])] = static_cast<int>(k);
    }
    det.classifier_.remap_features(old_to_new, static_cast<int>(used.size()));
    det.dict_ = select_entries(det.dict_, used);
    x = select_columns(x, used);
  };
  train_and_trim();

  for (int round = 0; round < params.hard_negative_rounds; ++round) {
    int added_total = 0;
    // Mining looks at the top-scoring false positives whatever their score.
    PatchDetector miner = det;
    miner.params_.score_threshold = -std::numeric_limits<double>::infinity();
    miner.params_.box_vote_iou = 0.0;  // a hard negative is the window as scored
    const std::size_t n_mine = params.max_mining_images > 0 ?
      std::min(images.size(), static_cast<std::size_t>(params.max_mining_images)) : images.size();
    for (std::size_t j = 0; j < n_mine; ++j) {
      const std::size_t i = j * images.size() / n_mine;
      std::vector<Box> windows;
      const auto dets = miner.detect(images[i].image, images[i].depth, images[i].scanner_depth, images[i].fx,
        images[i].fy, nullptr, nullptr, &windows);
      int added = 0;
      for (std::size_t k = 0; k < dets.size(); ++k) {  // best first
        const Detection & d = dets[k];
        if (added >= params.hard_negatives_per_image) {
          break;
        }
        if (!may_be_negative(d.box, images[i])) {
          continue;
        }
        append_features(x, crop_window(ims[i], windows[k], win, pad), det.dict_);
        y.push_back(-1);
        ++added;
      }
      added_total += added;
    }
    rep.hard_negatives += added_total;
    if (added_total == 0) {
      break;
    }
    train_and_trim();
  }
  // The cascade's thresholds: each checkpoint lets through cascade_keep of the training positives
  // (the first rep.positives rows) that passed the checkpoints before it. Checkpoints at or past
  // the last stump would cut nothing: the detector keeps the others only.
  const auto & stumps = det.classifier_.stumps();
  det.params_.cascade_stumps.clear();
  std::vector<double> partial(static_cast<std::size_t>(rep.positives), 0.0);
  std::vector<int> alive(static_cast<std::size_t>(rep.positives));
  for (int i = 0; i < rep.positives; ++i) {
    alive[static_cast<std::size_t>(i)] = i;
  }
  std::size_t done = 0;
  for (const int checkpoint : params.cascade_stumps) {
    const auto upto = static_cast<std::size_t>(checkpoint);
    if (upto >= stumps.size()) {
      break;
    }
    for (; done < upto; ++done) {
      const Stump & stump = stumps[done];
      for (const int i : alive) {
        partial[static_cast<std::size_t>(i)] += stump.output(x.row(i)[stump.feature]);
      }
    }
    std::vector<double> v;
    for (const int i : alive) {
      v.push_back(partial[static_cast<std::size_t>(i)]);
    }
    const auto drop = static_cast<std::size_t>(std::floor((1.0 - params.cascade_keep) * static_cast<double>(v.size())));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(drop), v.end());
    const double threshold = std::nextafter(v[drop], -std::numeric_limits<double>::infinity());
    det.params_.cascade_stumps.push_back(checkpoint);
    det.params_.cascade_thresholds.push_back(threshold);
    std::erase_if(alive, [&](int i) { return !(partial[static_cast<std::size_t>(i)] > threshold); });
  }
  rep.final_patches = static_cast<int>(det.dict_.entries.size());
  rep.loss = det.classifier_.training_loss();
  if (report != nullptr) {
    *report = rep;
  }
  return det;
}

std::vector<Detection> PatchDetector::detect(const cv::Mat & image, const cv::Mat & depth,
  double fx, double fy, DetectionStats * stats, PyramidCache * cache) const
{
  return detect(image, depth, cv::Mat(), fx, fy, stats, cache, nullptr);
}

std::vector<Detection> PatchDetector::detect(const cv::Mat & image, const cv::Mat & depth,
  const cv::Mat & scanner_depth, double fx, double fy, DetectionStats * stats, PyramidCache * cache) const
{
  return detect(image, depth, scanner_depth, fx, fy, stats, cache, nullptr);
}

std::vector<Detection> PatchDetector::detect(const cv::Mat & image, const cv::Mat & depth,
  const cv::Mat & scanner_depth, double fx, double fy, DetectionStats * stats, PyramidCache * cache,
  std::vector<Box> * windows) const
{
  check_inputs(image, depth, scanner_depth, params_);
  const bool pruning = params_.use_depth && params_.pruning.enabled;
  if (pruning && (!(fx > 0.0) || !(fy > 0.0))) {
    throw std::invalid_argument("PatchDetector::detect: depth pruning needs fx > 0 and fy > 0");
  }
  if (dict_.entries.empty()) {
    throw std::invalid_argument("PatchDetector::detect: detector is not trained");
  }
  PyramidCache own;
  PyramidCache & pyramid = cache != nullptr ? *cache : own;
  const DetectorImages im{to_gray(image), params_.use_depth ? depth : cv::Mat(),
    pyramid.impl_->bind(image, params_.use_depth ? depth : cv::Mat(),
    params_.use_no_return ? scanner_depth : cv::Mat())};
  const cv::Mat & gray = im.gray;
  const cv::Size win = params_.window;
  const Stages stages = stages_of(*this);
  // Pyramid levels down to the first smaller than the window.
  std::vector<double> level_scales;
  for (double s : pyramid_scales(params_)) {
    if (std::lround(gray.cols * s) < win.width || std::lround(gray.rows * s) < win.height) {
      break;
    }
    level_scales.push_back(s);
  }
  struct LevelResult
  {
    std::vector<Box> boxes;
    std::vector<double> scores;
    DetectionStats stats;
  };
  // Per-thread, so their memory (every window of a level with a low threshold) is kept from call
  // to call.
  thread_local std::vector<LevelResult> kept_levels;
  std::vector<LevelResult> & levels = kept_levels;  // this thread's, also in the tasks below
  levels.resize(level_scales.size());
  for (LevelResult & l : levels) {
    l.boxes.clear();
    l.scores.clear();
    l.stats = DetectionStats{};
  }
  // One level per task, both cores busy on different levels (largest first: the pool hands the
  // tasks out in index order), so the serial parts of a level (pyramid images, integral images,
  // depth medians, scoring) overlap too. The parallel loops inside a level then run in the
  // level's thread. Each level's windows are scored as in a serial run, and the levels are
  // merged in order below: the output does not depend on the thread count.
  cv::parallel_for_(cv::Range(0, static_cast<int>(level_scales.size())), [&](const cv::Range & range) {
      for (int li = range.start; li < range.end; ++li) {
        const double s = level_scales[static_cast<std::size_t>(li)];
        PyramidCache::Level & level = pyramid.impl_->level(
          cv::Size(static_cast<int>(std::lround(gray.cols * s)), static_cast<int>(std::lround(gray.rows * s))),
          params_.use_depth);
        LevelResult & out = levels[static_cast<std::size_t>(li)];
        detect_level(*this, im, s, fx, fy, stages, level, out.boxes, out.scores, out.stats);
      }
    }, static_cast<double>(level_scales.size()));
  DetectionStats st;
  thread_local std::vector<Box> boxes;
  thread_local std::vector<double> scores;
  boxes.clear();
  scores.clear();
  for (const LevelResult & l : levels) {
    boxes.insert(boxes.end(), l.boxes.begin(), l.boxes.end());
    scores.insert(scores.end(), l.scores.begin(), l.scores.end());
    st.windows += l.stats.windows;
    st.pruned += l.stats.pruned;
    st.scored += l.stats.scored;
    st.cascade_rejected += l.stats.cascade_rejected;
  }
  // The windows (over the border where they overhang) and their boxes in the image.
  thread_local std::vector<Box> clipped;
  clipped.clear();
  const double width = gray.cols;
  for (const Box & b : boxes) {
    const double x0 = std::max(0.0, b.x);
    clipped.push_back(Box{x0, b.y, std::min(width, b.x + b.w) - x0, b.h});
  }
  const auto kept = non_maximum_suppression(clipped, scores, params_.nms_iou,
    static_cast<std::size_t>(params_.max_detections));
  const std::vector<Box> voted = params_.box_vote_iou > 0.0 ?
    vote_boxes(clipped, scores, kept, params_.box_vote_iou, params_.box_vote_scale) : std::vector<Box>{};
  std::vector<Detection> out;
  if (windows != nullptr) {
    windows->clear();
  }
  for (std::size_t i = 0; i < kept.size() && static_cast<int>(out.size()) < params_.max_detections; ++i) {
    const std::size_t k = kept[i];
    out.push_back(Detection{0, params_.class_name, voted.empty() ? clipped[k] : voted[i], scores[k]});
    if (windows != nullptr) {
      windows->push_back(boxes[k]);
    }
  }
  if (stats != nullptr) {
    *stats = st;
  }
  return out;
}

PatchDetector PatchDetector::with_params(const PatchDetector & trained, const PatchDetectorParams & params)
{
  validate(params);
  const auto & t = trained.params_;
  if (params.class_name != t.class_name || params.window != t.window || params.use_depth != t.use_depth ||
    params.use_no_return != t.use_no_return)
  {
    throw std::invalid_argument(
      "PatchDetector::with_params: class_name, window, use_depth and use_no_return must match the trained detector");
  }
  PatchDetector d = trained;
  d.params_ = params;
  d.params_.dictionary = t.dictionary;
  d.params_.boost = t.boost;
  d.params_.cascade_stumps = t.cascade_stumps;
  d.params_.cascade_thresholds = t.cascade_thresholds;
  return d;
}

std::string PatchDetector::to_yaml() const
{
  const auto & p = params_;
  YAML::Emitter o;
  o.SetFloatPrecision(9);
  o.SetDoublePrecision(17);
  o << YAML::BeginMap;
  o << YAML::Key << "format" << YAML::Value << "mantis_patch_detector/1";
  o << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  o << YAML::Key << "class_name" << YAML::Value << p.class_name;
  o << YAML::Key << "window" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.window.width << p.window.height << YAML::EndSeq;
  o << YAML::Key << "use_depth" << YAML::Value << p.use_depth;
  if (p.use_no_return) {  // absent = false: files of detectors without the channel stay as they were
    o << YAML::Key << "use_no_return" << YAML::Value << true;
  }
  o << YAML::Key << "stride" << YAML::Value << p.stride;
  o << YAML::Key << "border_overhang" << YAML::Value << p.border_overhang;
  o << YAML::Key << "max_scale" << YAML::Value << p.max_scale;
  o << YAML::Key << "min_scale" << YAML::Value << p.min_scale;
  o << YAML::Key << "scale_step" << YAML::Value << p.scale_step;
  o << YAML::Key << "nms_iou" << YAML::Value << p.nms_iou;
  o << YAML::Key << "score_threshold" << YAML::Value << p.score_threshold;
  o << YAML::Key << "max_detections" << YAML::Value << p.max_detections;
  if (p.box_vote_iou > 0.0) {  // absent = off: files of detectors without voting stay as they were
    o << YAML::Key << "box_vote" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "iou" <<
      YAML::Value << p.box_vote_iou << YAML::Key << "scale" << YAML::Value << p.box_vote_scale << YAML::EndMap;
  }
  if (!p.cascade_stumps.empty()) {  // absent = no cascade: files of detectors without one stay as they were
    o << YAML::Key << "cascade" << YAML::Value << YAML::BeginMap;
    o << YAML::Key << "stumps" << YAML::Value << YAML::Flow << p.cascade_stumps;
    o << YAML::Key << "thresholds" << YAML::Value << YAML::Flow << p.cascade_thresholds;
    o << YAML::EndMap;
  }
  o << YAML::Key << "pruning" << YAML::Value << YAML::BeginMap;
  o << YAML::Key << "enabled" << YAML::Value << p.pruning.enabled;
  o << YAML::Key << "min_valid_fraction" << YAML::Value << p.pruning.min_valid_fraction;
  o << YAML::Key << "surface_band" << YAML::Value << p.pruning.surface_band;
  o << YAML::Key << "min_surface_fraction" << YAML::Value << p.pruning.min_surface_fraction;
  o << YAML::Key << "min_width" << YAML::Value << p.pruning.min_width;
  o << YAML::Key << "max_width" << YAML::Value << p.pruning.max_width;
  o << YAML::Key << "min_height" << YAML::Value << p.pruning.min_height;
  o << YAML::Key << "max_height" << YAML::Value << p.pruning.max_height;
  o << YAML::EndMap << YAML::EndMap;
  o << YAML::Key << "patches" << YAML::Value << YAML::BeginSeq;
  for (const auto & e : dict_.entries) {
    o << YAML::BeginMap;
    o << YAML::Key << "channel" << YAML::Value << static_cast<int>(e.channel);
    o << YAML::Key << "offset" << YAML::Value << YAML::Flow << YAML::BeginSeq << e.offset.x << e.offset.y << YAML::EndSeq;
    o << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << e.patch.cols << e.patch.rows << YAML::EndSeq;
    o << YAML::Key << "values" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int y = 0; y < e.patch.rows; ++y) {
      for (int x = 0; x < e.patch.cols; ++x) {
        o << e.patch.at<float>(y, x);
      }
    }
    o << YAML::EndSeq << YAML::EndMap;
  }
  o << YAML::EndSeq;
  o << YAML::Key << "classifier" << YAML::Value << YAML::Load(classifier_.to_yaml());
  o << YAML::EndMap;
  return std::string(o.c_str()) + "\n";
}

PatchDetector PatchDetector::from_yaml(const std::string & text)
{
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument(std::string("patch detector model: not valid YAML: ") + e.what());
  }
  auto need = [](const YAML::Node & n, const char * key, const std::string & where) {
    if (!n[key]) {
      throw std::invalid_argument("patch detector model: " + where + " lacks '" + key + "'");
    }
    return n[key];
  };
  if (!root["format"] || root["format"].as<std::string>() != "mantis_patch_detector/1") {
    throw std::invalid_argument("patch detector model: 'format' must be mantis_patch_detector/1");
  }
  PatchDetector d;
  try {
    const YAML::Node p = need(root, "params", "model");
    auto & q = d.params_;
    q.class_name = need(p, "class_name", "params").as<std::string>();
    const YAML::Node w = need(p, "window", "params");
    q.window = cv::Size(w[0].as<int>(), w[1].as<int>());
    q.use_depth = need(p, "use_depth", "params").as<bool>();
    q.use_no_return = p["use_no_return"] ? p["use_no_return"].as<bool>() : false;
    q.stride = need(p, "stride", "params").as<int>();
    // Optional: files written before windows could overhang the border have none.
    q.border_overhang = p["border_overhang"] ? p["border_overhang"].as<double>() : 0.0;
    q.max_scale = need(p, "max_scale", "params").as<double>();
    q.min_scale = need(p, "min_scale", "params").as<double>();
    q.scale_step = need(p, "scale_step", "params").as<double>();
    q.nms_iou = need(p, "nms_iou", "params").as<double>();
    q.score_threshold = need(p, "score_threshold", "params").as<double>();
    q.max_detections = need(p, "max_detections", "params").as<int>();
    if (p["box_vote"]) {
      const YAML::Node v = p["box_vote"];
      q.box_vote_iou = need(v, "iou", "params.box_vote").as<double>();
      q.box_vote_scale = need(v, "scale", "params.box_vote").as<double>();
    }
    if (p["cascade"]) {
      const YAML::Node c = p["cascade"];
      q.cascade_stumps = need(c, "stumps", "params.cascade").as<std::vector<int>>();
      q.cascade_thresholds = need(c, "thresholds", "params.cascade").as<std::vector<double>>();
      if (q.cascade_thresholds.size() != q.cascade_stumps.size()) {
        throw std::invalid_argument("patch detector model: params.cascade.thresholds must hold one threshold per "
          "checkpoint in params.cascade.stumps");
      }
    }
    const YAML::Node r = need(p, "pruning", "params");
    q.pruning.enabled = need(r, "enabled", "pruning").as<bool>();
    q.pruning.min_valid_fraction = need(r, "min_valid_fraction", "pruning").as<double>();
    q.pruning.surface_band = need(r, "surface_band", "pruning").as<double>();
    q.pruning.min_surface_fraction = need(r, "min_surface_fraction", "pruning").as<double>();
    q.pruning.min_width = need(r, "min_width", "pruning").as<double>();
    q.pruning.max_width = need(r, "max_width", "pruning").as<double>();
    q.pruning.min_height = need(r, "min_height", "pruning").as<double>();
    q.pruning.max_height = need(r, "max_height", "pruning").as<double>();
    d.dict_.window = q.window;
    std::size_t i = 0;
    for (const auto & e : need(root, "patches", "model")) {
      const std::string where = "patches[" + std::to_string(i++) + "]";
      PatchEntry pe;
      const int c = need(e, "channel", where).as<int>();
      const int last = q.use_no_return ? 3 : q.use_depth ? 2 : 1;
      if (c < 0 || c > last) {
        throw std::invalid_argument("patch detector model: " + where + ".channel must be 0 .. " + std::to_string(last) +
          " (intensity, gradient" + (q.use_depth ? ", depth" : "") + (q.use_no_return ? ", no-return" : "") +
          ")");
      }
      pe.channel = static_cast<Channel>(c);
      const YAML::Node off = need(e, "offset", where);
      pe.offset = cv::Point(off[0].as<int>(), off[1].as<int>());
      const YAML::Node sz = need(e, "size", where);
      const int pw = sz[0].as<int>();
      const int ph = sz[1].as<int>();
      const YAML::Node v = need(e, "values", where);
      if (pw < 1 || ph < 1 || v.size() != static_cast<std::size_t>(pw * ph)) {
        throw std::invalid_argument("patch detector model: " + where + ".values must hold size[0]*size[1] numbers");
      }
      pe.patch.create(ph, pw, CV_32F);
      for (int k = 0; k < pw * ph; ++k) {
        pe.patch.at<float>(k / pw, k % pw) = v[static_cast<std::size_t>(k)].as<float>();
      }
      d.dict_.entries.push_back(pe);
    }
    d.classifier_ = BoostedClassifier::from_yaml(YAML::Dump(need(root, "classifier", "model")));
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument(std::string("patch detector model: bad value: ") + e.what());
  }
  validate(d.params_);
  if (d.classifier_.num_features() != static_cast<int>(d.dict_.entries.size())) {
    throw std::invalid_argument("patch detector model: classifier num_features differs from the patch count");
  }
  if (!d.params_.cascade_stumps.empty() &&
    d.params_.cascade_stumps.back() > static_cast<int>(d.classifier_.stumps().size()))
  {
    throw std::invalid_argument("patch detector model: params.cascade.stumps (last " +
      std::to_string(d.params_.cascade_stumps.back()) + ") exceeds the classifier's " +
      std::to_string(d.classifier_.stumps().size()) + " stumps");
  }
  return d;
}

double PatchDetector::score_window(const cv::Mat & image, const cv::Mat & depth, const Box & box,
  const cv::Mat & scanner_depth) const
{
  if (!(box.w > 0.0) || !(box.h > 0.0)) {
    throw std::invalid_argument("PatchDetector::score_window: empty box");
  }
  // The no-return mask only where the crop reads it: the box, the crop's context around it
  // (kNeighbourhoodRadius crop pixels) and a pixel for the interpolation.
  const double margin = kNeighbourhoodRadius * box.w / params_.window.width + 2.0;
  const double top = box.y + box.h / 2.0 - (params_.window.height / 2.0) * box.w / params_.window.width - margin;
  const int x0 = static_cast<int>(std::floor(box.x - margin));
  const int y0 = static_cast<int>(std::floor(top));
  const cv::Rect reads(x0, y0, static_cast<int>(std::ceil(box.x + box.w + margin)) - x0,
    static_cast<int>(std::ceil(top + params_.window.height * box.w / params_.window.width + 2.0 * margin)) - y0);
  const DetectorImages im = detector_images(image, depth, scanner_depth, params_, reads);
  FeatureMatrix x;
  append_features(x, crop_window(im, box, params_.window, kNeighbourhoodRadius), dict_);
  return classifier_.score(x.row(0));
}

}  // namespace mantis::detection
