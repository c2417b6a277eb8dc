#include "mantis_detection/patch_dictionary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

namespace mantis::detection
{

const cv::Mat & ChannelImages::get(Channel c) const
{
  switch (c) {
    case Channel::kIntensity: return intensity;
    case Channel::kGradient: return gradient;
    case Channel::kDepth: return depth;
  }
  throw std::invalid_argument("ChannelImages::get: unknown channel");
}

ChannelImages compute_channels(const cv::Mat & image, const cv::Mat & depth)
{
  if (image.empty()) {
    throw std::invalid_argument("compute_channels: image is empty");
  }
  ChannelImages out;
  cv::Mat gray;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    gray.convertTo(out.intensity, CV_32F, 1.0 / 255.0);
  } else if (image.type() == CV_8UC1) {
    image.convertTo(out.intensity, CV_32F, 1.0 / 255.0);
  } else if (image.type() == CV_32FC1) {
    out.intensity = image.clone();
  } else {
    throw std::invalid_argument(
      "compute_channels: image must be CV_8UC1, CV_8UC3 or CV_32FC1, got type " +
      std::to_string(image.type()));
  }
  cv::Mat dx;
  cv::Mat dy;
  cv::Sobel(out.intensity, dx, CV_32F, 1, 0, 3);
  cv::Sobel(out.intensity, dy, CV_32F, 0, 1, 3);
  cv::magnitude(dx, dy, out.gradient);
  if (!depth.empty()) {
    if (depth.type() != CV_32FC1 || depth.size() != image.size()) {
      throw std::invalid_argument(
        "compute_channels: depth must be CV_32FC1 of the image size (" +
        std::to_string(image.cols) + "x" + std::to_string(image.rows) + ")");
    }
    out.depth = depth.clone();
  }
  return out;
}

void validate(const DictionaryParams & params)
{
  if (params.num_patches < 1) {
    throw std::invalid_argument("DictionaryParams.num_patches must be >= 1");
  }
  if (params.min_patch_size < 3 || params.max_patch_size < params.min_patch_size) {
    throw std::invalid_argument(
      "DictionaryParams: need 3 <= min_patch_size <= max_patch_size, got " +
      std::to_string(params.min_patch_size) + ", " + std::to_string(params.max_patch_size));
  }
  if (params.channels.empty()) {
    throw std::invalid_argument("DictionaryParams.channels is empty");
  }
}

namespace
{

double median_of(std::vector<float> v)
{
  if (v.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

std::vector<float> valid_values(const cv::Mat & m)
{
  std::vector<float> v;
  v.reserve(m.total());
  for (int y = 0; y < m.rows; ++y) {
    const float * row = m.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x) {
      if (std::isfinite(row[x])) {
        v.push_back(row[x]);
      }
    }
  }
  return v;
}

/// Replaces NaN with the median of the valid values (0 when there are none).
cv::Mat fill_missing(const cv::Mat & depth)
{
  const double med = median_of(valid_values(depth));
  const float fill = std::isfinite(med) ? static_cast<float>(med) : 0.0f;
  cv::Mat out = depth.clone();
  for (int y = 0; y < out.rows; ++y) {
    float * row = out.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (!std::isfinite(row[x])) {
        row[x] = fill;
      }
    }
  }
  return out;
}

double stddev_of(const cv::Mat & m)
{
  cv::Scalar mean;
  cv::Scalar sd;
  cv::meanStdDev(m, mean, sd);
  return sd[0];
}

}  // namespace

PatchDictionary build_dictionary(
  const std::vector<ChannelImages> & positive_windows, cv::Size window,
  const DictionaryParams & params)
{
  validate(params);
  if (positive_windows.empty()) {
    throw std::invalid_argument("build_dictionary: no positive windows");
  }
  const int max_side = std::min({params.max_patch_size, window.width, window.height});
  if (max_side < params.min_patch_size) {
    throw std::invalid_argument("build_dictionary: window smaller than min_patch_size");
  }
  for (const auto & w : positive_windows) {
    if (w.intensity.size() != window) {
      throw std::invalid_argument("build_dictionary: a positive window is not of the canonical size");
    }
  }
  std::mt19937_64 rng(params.seed);
  auto uniform = [&rng](int lo, int hi) {
    return std::uniform_int_distribution<int>(lo, hi)(rng);
  };
  PatchDictionary dict;
  dict.window = window;
  const int max_tries = 50 * params.num_patches;
  for (int tries = 0; tries < max_tries &&
    static_cast<int>(dict.entries.size()) < params.num_patches; ++tries)
  {
    const auto & w = positive_windows[static_cast<std::size_t>(
      uniform(0, static_cast<int>(positive_windows.size()) - 1))];
    const Channel c = params.channels[static_cast<std::size_t>(
      uniform(0, static_cast<int>(params.channels.size()) - 1))];
    // Odd sides: the depth median of a template then has a centre element.
    int side = uniform(params.min_patch_size, max_side);
    if (side % 2 == 0) {
      side = side + 1 <= max_side ? side + 1 : side - 1;
    }
    if (side < 3) {
      continue;
    }
    const cv::Point off(uniform(0, window.width - side), uniform(0, window.height - side));
    const cv::Mat & src = w.get(c);
    if (src.empty()) {
      continue;
    }
    cv::Mat patch = src(cv::Rect(off.x, off.y, side, side)).clone();
    if (c == Channel::kDepth) {
      if (valid_values(patch).size() < patch.total() / 2) {
        continue;
      }
      patch = fill_missing(patch);
      if (stddev_of(patch) < params.min_patch_std_depth) {
        continue;
      }
    } else if (stddev_of(patch) < params.min_patch_std_intensity) {
      continue;
    }
    dict.entries.push_back(PatchEntry{c, patch, off});
  }
  if (dict.entries.empty()) {
    throw std::invalid_argument(
      "build_dictionary: no positive window has a structured patch in the requested channels");
  }
  return dict;
}

namespace
{

/// What every template on one channel image shares: the (filled) image, its integral images and,
/// for depth, the quantised image and its median filters per template side.
struct ChannelPrep
{
  cv::Mat img;
  cv::Mat sum;
  cv::Mat sqsum;
  double dmin = 0.0;
  double step = 1.0;
  cv::Mat q;
  std::map<int, cv::Mat> medians;  ///< side -> median-filtered q

  ChannelPrep(const cv::Mat & image, Channel channel, const std::vector<int> & sides)
  {
    img = channel == Channel::kDepth ? fill_missing(image) : image;
    cv::integral(img, sum, sqsum, CV_64F, CV_64F);
    if (channel == Channel::kDepth) {
      double dmax = 0.0;
      cv::minMaxLoc(img, &dmin, &dmax);
      step = std::max((dmax - dmin) / 255.0, 1e-9);
      img.convertTo(q, CV_8U, 1.0 / step, -dmin / step);
      for (int side : sides) {
        if (medians.count(side) == 0) {
          cv::medianBlur(q, medians[side], side);
        }
      }
    }
  }
};

/// Correlation sum_ij t(i, j) img(y + i, x + j) over valid positions (direct filtering; no DFT for
/// these small templates).
cv::Mat correlate_valid(const cv::Mat & img, const cv::Mat & t)
{
  cv::Mat full;
  cv::filter2D(img, full, CV_32F, t, cv::Point(0, 0), 0.0, cv::BORDER_CONSTANT);
  return full(cv::Rect(0, 0, img.cols - t.cols + 1, img.rows - t.rows + 1));
}

cv::Mat ncc_prepared(const ChannelPrep & prep, const cv::Mat & templ, Channel channel, double min_depth_std,
  DepthMedian median)
{
  const cv::Mat & img = prep.img;
  const double n = static_cast<double>(templ.total());
  cv::Mat result(img.rows - templ.rows + 1, img.cols - templ.cols + 1, CV_32F);
  auto box_sums = [&](int x, int y, double & s, double & s2) {
      const int x1 = x + templ.cols;
      const int y1 = y + templ.rows;
      s = prep.sum.at<double>(y1, x1) - prep.sum.at<double>(y, x1) - prep.sum.at<double>(y1, x) +
        prep.sum.at<double>(y, x);
      s2 = prep.sqsum.at<double>(y1, x1) - prep.sqsum.at<double>(y, x1) - prep.sqsum.at<double>(y1, x) +
        prep.sqsum.at<double>(y, x);
    };
  if (channel != Channel::kDepth) {
    // Mean-normalised cross-correlation (= OpenCV TM_CCOEFF_NORMED): with t0 = t - mean(t),
    // sum t0 * w = sum t0 * (w - mean(w)); 0 where the image patch is flat.
    const cv::Mat t0 = templ - cv::mean(templ)[0];
    const double t_norm = std::sqrt(t0.dot(t0));
    const cv::Mat cross = correlate_valid(img, t0);
    for (int y = 0; y < result.rows; ++y) {
      float * r = result.ptr<float>(y);
      const float * c = cross.ptr<float>(y);
      for (int x = 0; x < result.cols; ++x) {
        double s = 0.0;
        double s2 = 0.0;
        box_sums(x, y, s, s2);
        const double wv = s2 - s * s / n;
        if (wv < 1e-10 * n || t_norm <= 0.0) {
          r[x] = 0.0f;
          continue;
        }
        r[x] = static_cast<float>(std::clamp(c[x] / (t_norm * std::sqrt(wv)), -1.0, 1.0));
      }
    }
    return result;
  }
  if (templ.cols % 2 == 0 || templ.rows != templ.cols) {
    throw std::invalid_argument("ncc_map: depth templates must be square with an odd side");
  }
  std::vector<float> tv(templ.begin<float>(), templ.end<float>());
  const double tmed = median_of(tv);
  const cv::Mat t0 = templ - static_cast<float>(tmed);
  const double t_sum = cv::sum(t0)[0];
  const double t_norm = std::sqrt(t0.dot(t0));
  const cv::Mat cross = correlate_valid(img, t0);
  const cv::Mat & qmed = prep.medians.at(templ.cols);
  const int half = templ.cols / 2;
  for (int y = 0; y < result.rows; ++y) {
    float * r = result.ptr<float>(y);
    const float * c = cross.ptr<float>(y);
    for (int x = 0; x < result.cols; ++x) {
      double s = 0.0;
      double s2 = 0.0;
      box_sums(x, y, s, s2);
      const double var = s2 / n - (s / n) * (s / n);
      if (var < min_depth_std * min_depth_std || t_norm <= 0.0) {
        r[x] = 0.0f;
        continue;
      }
      double m = prep.dmin + prep.step * qmed.at<std::uint8_t>(y + half, x + half);
      if (median == DepthMedian::kExact) {
        const cv::Mat win = img(cv::Rect(x, y, templ.cols, templ.rows)).clone();
        m = median_of(std::vector<float>(win.begin<float>(), win.end<float>()));
      }
      const double num = c[x] - m * t_sum;
      const double w2 = s2 - 2.0 * m * s + n * m * m;
      r[x] = w2 > 0.0 ? static_cast<float>(num / (t_norm * std::sqrt(w2))) : 0.0f;
    }
  }
  return result;
}

}  // namespace

cv::Mat ncc_map(const cv::Mat & image, const cv::Mat & templ, Channel channel, double min_depth_std,
  DepthMedian median)
{
  if (image.type() != CV_32FC1 || templ.type() != CV_32FC1) {
    throw std::invalid_argument("ncc_map: image and template must be CV_32FC1");
  }
  if (templ.cols > image.cols || templ.rows > image.rows) {
    throw std::invalid_argument("ncc_map: template larger than image");
  }
  if (channel == Channel::kDepth && (templ.cols % 2 == 0 || templ.rows != templ.cols)) {
    throw std::invalid_argument("ncc_map: depth templates must be square with an odd side");
  }
  const ChannelPrep prep(image, channel, {templ.cols});
  return ncc_prepared(prep, templ, channel, min_depth_std, median);
}

double ncc_reference(const cv::Mat & image, const cv::Mat & templ, cv::Point top_left,
  Channel channel, double min_depth_std)
{
  const cv::Mat img = channel == Channel::kDepth ? fill_missing(image) : image;
  const cv::Mat w = img(cv::Rect(top_left.x, top_left.y, templ.cols, templ.rows));
  const double n = static_cast<double>(templ.total());
  double tc = 0.0;
  double wc = 0.0;
  if (channel == Channel::kDepth) {
    tc = median_of(std::vector<float>(templ.begin<float>(), templ.end<float>()));
    cv::Mat wcopy = w.clone();
    wc = median_of(std::vector<float>(wcopy.begin<float>(), wcopy.end<float>()));
  } else {
    tc = cv::mean(templ)[0];
    wc = cv::mean(w)[0];
  }
  double num = 0.0;
  double tt = 0.0;
  double ww = 0.0;
  double s = 0.0;
  double s2 = 0.0;
  for (int y = 0; y < templ.rows; ++y) {
    for (int x = 0; x < templ.cols; ++x) {
      const double a = templ.at<float>(y, x) - tc;
      const double b = w.at<float>(y, x) - wc;
      num += a * b;
      tt += a * a;
      ww += b * b;
      s += w.at<float>(y, x);
      s2 += static_cast<double>(w.at<float>(y, x)) * w.at<float>(y, x);
    }
  }
  const double var = s2 / n - (s / n) * (s / n);
  const double min_var = channel == Channel::kDepth ? min_depth_std * min_depth_std : 1e-10;
  if (var < min_var || tt <= 0.0 || ww <= 0.0) {
    return 0.0;
  }
  return num / std::sqrt(tt * ww);
}

std::vector<cv::Mat> response_maps(const ChannelImages & channels, const PatchDictionary & dict)
{
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT,
    cv::Size(kNeighbourhood, kNeighbourhood));
  // One preparation per channel the dictionary uses (integral images, depth medians per side).
  std::map<int, std::vector<int>> sides;
  for (const auto & e : dict.entries) {
    const cv::Mat & img = channels.get(e.channel);
    if (img.empty()) {
      throw std::invalid_argument("response_maps: dictionary uses a channel the image lacks (depth)");
    }
    sides[static_cast<int>(e.channel)].push_back(e.patch.cols);
  }
  std::map<int, std::unique_ptr<ChannelPrep>> preps;
  for (const auto & [c, sd] : sides) {
    preps[c] = std::make_unique<ChannelPrep>(channels.get(static_cast<Channel>(c)), static_cast<Channel>(c), sd);
  }
  std::vector<cv::Mat> maps(dict.entries.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(dict.entries.size())), [&](const cv::Range & range) {
      for (int k = range.start; k < range.end; ++k) {
        const auto & e = dict.entries[static_cast<std::size_t>(k)];
        const cv::Mat & img = channels.get(e.channel);
        if (img.cols < e.patch.cols || img.rows < e.patch.rows) {
          continue;
        }
        const cv::Mat raw = ncc_prepared(*preps.at(static_cast<int>(e.channel)), e.patch, e.channel, 0.003,
          DepthMedian::kQuantised);
        cv::dilate(raw, maps[static_cast<std::size_t>(k)], kernel);
      }
    });
  return maps;
}

void sample_features(const std::vector<cv::Mat> & maps, const PatchDictionary & dict,
  cv::Point window_top_left, float * out)
{
  for (std::size_t k = 0; k < dict.entries.size(); ++k) {
    const cv::Mat & m = maps[k];
    const int x = window_top_left.x + dict.entries[k].offset.x;
    const int y = window_top_left.y + dict.entries[k].offset.y;
    out[k] = (x >= 0 && y >= 0 && x < m.cols && y < m.rows) ? m.at<float>(y, x) : 0.0f;
  }
}

PatchDictionary select_entries(const PatchDictionary & dict, const std::vector<int> & keep)
{
  PatchDictionary out;
  out.window = dict.window;
  for (int k : keep) {
    if (k < 0 || k >= static_cast<int>(dict.entries.size())) {
      throw std::invalid_argument("select_entries: index " + std::to_string(k) + " out of range");
    }
    out.entries.push_back(dict.entries[static_cast<std::size_t>(k)]);
  }
  return out;
}

}  // namespace mantis::detection
