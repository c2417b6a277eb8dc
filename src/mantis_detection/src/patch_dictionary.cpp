#include "mantis_detection/patch_dictionary.hpp"

#include "mat_pool.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

#if defined(__x86_64__) && defined(__GNUC__)
#define MANTIS_DETECTION_X86_DISPATCH 1
/// Bodies compiled three times (baseline, AVX2, AVX-512F with 512-bit vectors) and picked at run
/// time where the CPU has the instructions: element-wise double arithmetic gives the same values
/// at any width (none of these targets enables FMA, so nothing is contracted).
#define MANTIS_INLINE_BODY inline __attribute__((always_inline))
#define MANTIS_TARGET_AVX2 __attribute__((target("avx2")))
#define MANTIS_TARGET_AVX512 __attribute__((target("avx512f,prefer-vector-width=512")))
/// Defines `name(args)` calling `name##_body(call)` in the widest variant the CPU runs.
#define MANTIS_DISPATCHED(name, params, call) \
  MANTIS_TARGET_AVX512 void name##_avx512 params {name##_body call;} \
  MANTIS_TARGET_AVX2 void name##_avx2 params {name##_body call;} \
  void name##_default params {name##_body call;} \
  void name params \
  { \
    const int isa = isa_level(); \
    if (isa == 2) {name##_avx512 call;} else if (isa == 1) {name##_avx2 call;} else {name##_default call;} \
  }
#else
#define MANTIS_INLINE_BODY inline
#define MANTIS_DISPATCHED(name, params, call) void name params {name##_body call;}
#endif

namespace mantis::detection
{

#ifdef MANTIS_DETECTION_X86_DISPATCH
namespace
{
/// The widest variant of the dispatched code this CPU runs, for every kernel here: 2 = AVX-512F
/// (with AVX2 and FMA), 1 = AVX2 with FMA, 0 = the baseline build.
int isa_level()
{
  static const int level = !__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma") ? 0 :
    __builtin_cpu_supports("avx512f") ? 2 : 1;
  return level;
}
}  // namespace
#endif

const cv::Mat & ChannelImages::get(Channel c) const
{
  switch (c) {
    case Channel::kIntensity: return intensity;
    case Channel::kGradient: return gradient;
    case Channel::kDepth: return depth;
    case Channel::kNoReturn: return no_return;
  }
  throw std::invalid_argument("ChannelImages::get: unknown channel");
}

const char * channel_name(Channel c)
{
  switch (c) {
    case Channel::kIntensity: return "intensity";
    case Channel::kGradient: return "gradient";
    case Channel::kDepth: return "depth";
    case Channel::kNoReturn: return "no-return";
  }
  return "unknown";
}

cv::Mat no_return_mask(const cv::Mat & scanner_depth)
{
  if (scanner_depth.type() != CV_32FC1) {
    throw std::invalid_argument("no_return_mask: the scanner depth must be CV_32FC1 (metres), got type " +
      std::to_string(scanner_depth.type()));
  }
  cv::Mat out(scanner_depth.size(), CV_32FC1);
  for (int y = 0; y < scanner_depth.rows; ++y) {
    const float * in = scanner_depth.ptr<float>(y);
    float * o = out.ptr<float>(y);
    for (int x = 0; x < scanner_depth.cols; ++x) {
      o[x] = in[x] > 0.0f ? 0.0f : 1.0f;  // NaN compares false: no return
    }
  }
  return out;
}

ChannelImages compute_channels(const cv::Mat & image, const cv::Mat & depth, const cv::Mat & no_return)
{
  if (image.empty()) {
    throw std::invalid_argument("compute_channels: image is empty");
  }
  // Pooled memory (mat_pool.hpp): the detector computes these for every pyramid level.
  ChannelImages out;
  out.intensity = detail::pooled();
  out.gradient = detail::pooled();
  cv::Mat gray = detail::pooled();
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    gray.convertTo(out.intensity, CV_32F, 1.0 / 255.0);
  } else if (image.type() == CV_8UC1) {
    image.convertTo(out.intensity, CV_32F, 1.0 / 255.0);
  } else if (image.type() == CV_32FC1) {
    out.intensity = detail::pooled_clone(image);
  } else {
    throw std::invalid_argument(
      "compute_channels: image must be CV_8UC1, CV_8UC3 or CV_32FC1, got type " +
      std::to_string(image.type()));
  }
  cv::Mat dx = detail::pooled();
  cv::Mat dy = detail::pooled();
  cv::Sobel(out.intensity, dx, CV_32F, 1, 0, 3);
  cv::Sobel(out.intensity, dy, CV_32F, 0, 1, 3);
  cv::magnitude(dx, dy, out.gradient);
  // The optional channels, CV_32FC1 of the image's size (empty = none).
  const auto optional_channel = [&image](const cv::Mat & m, const char * what) {
      if (m.empty()) {
        return cv::Mat();
      }
      if (m.type() != CV_32FC1 || m.size() != image.size()) {
        throw std::invalid_argument(std::string("compute_channels: ") + what + " must be CV_32FC1 of the image size (" +
          std::to_string(image.cols) + "x" + std::to_string(image.rows) + ")");
      }
      return detail::pooled_clone(m);
    };
  out.depth = optional_channel(depth, "depth");
  out.no_return = optional_channel(no_return, "the no-return mask");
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

/// Median of the finite values of a CV_32FC1 image (NaN when there are none), in pooled scratch.
double median_of_valid(const cv::Mat & m)
{
  cv::Mat buf = detail::pooled(cv::Size(static_cast<int>(m.total()), 1), CV_32F);
  float * v = buf.ptr<float>();
  std::size_t n = 0;
  for (int y = 0; y < m.rows; ++y) {
    const float * row = m.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x) {
      if (std::isfinite(row[x])) {
        v[n++] = row[x];
      }
    }
  }
  if (n == 0) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

/// Replaces NaN with the median of the valid values (0 when there are none).
cv::Mat fill_missing(const cv::Mat & depth)
{
  const double med = median_of_valid(depth);
  const float fill = std::isfinite(med) ? static_cast<float>(med) : 0.0f;
  cv::Mat out = detail::pooled_clone(depth);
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

/// Bits set in each 8-bit value.
constexpr std::array<std::uint8_t, 256> kBitCount = [] {
    std::array<std::uint8_t, 256> t{};
    for (int i = 0; i < 256; ++i) {
      t[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>((i & 1) + ((i >> 1) & 1) + ((i >> 2) & 1) +
        ((i >> 3) & 1) + ((i >> 4) & 1) + ((i >> 5) & 1) + ((i >> 6) & 1) + ((i >> 7) & 1));
    }
    return t;
  }();

/// Widest window median_filter_u8 computes itself (one 16-byte load per window column).
constexpr int kMaxMedianSide = 15;

}  // namespace

cv::Mat median_filter_u8(const cv::Mat & src, int side)
{
  if (src.type() != CV_8UC1 || src.empty()) {
    throw std::invalid_argument("median_filter_u8: image must be a non-empty CV_8UC1");
  }
  if (side < 1 || side % 2 == 0) {
    throw std::invalid_argument("median_filter_u8: side must be odd and >= 1, got " + std::to_string(side));
  }
  if (side == 1) {
    return src.clone();
  }
  if (side > kMaxMedianSide) {
    cv::Mat dst;
    cv::medianBlur(src, dst, side);
    return dst;
  }
  const int r = side / 2;
  cv::Mat padded = detail::pooled();
  cv::copyMakeBorder(src, padded, r, r, r, r, cv::BORDER_REPLICATE);
  // The padded image's columns as rows (so a window column is 16 contiguous bytes, the last ones
  // spare), values shifted by -128 so that signed byte comparisons order them.
  cv::Mat cols = detail::pooled(cv::Size(padded.rows + 16, padded.cols), CV_8S);
  cols.setTo(0);
  for (int y = 0; y < padded.rows; ++y) {
    const std::uint8_t * p = padded.ptr<std::uint8_t>(y);
    for (int x = 0; x < padded.cols; ++x) {
      cols.at<std::int8_t>(x, y) = static_cast<std::int8_t>(p[x] - 128);
    }
  }
  cv::Mat dst = detail::pooled(src.size(), CV_8UC1);
  // The median of n = side^2 values is the value m of rank n / 2 (0-based): below <= rank <
  // below + equal, with below / equal the window's counts of values under / at m. Along each
  // output row the window slides by one column and the counts are updated from the column that
  // leaves and the one that enters; m then moves by one level at a time, recounting the window's
  // values at the new level (depth medians change slowly along a row).
  const int rank = side * side / 2;
  const unsigned mask = (1u << side) - 1u;
#if defined(__SSE2__)
  alignas(16) std::int8_t lanes[16];
  for (int i = 0; i < 16; ++i) {
    lanes[i] = static_cast<std::int8_t>(i < side ? -1 : 0);
  }
  const __m128i lane_mask = _mm_load_si128(reinterpret_cast<const __m128i *>(lanes));
#endif
  cv::parallel_for_(cv::Range(0, src.rows), [&](const cv::Range & rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        auto column = [&](int x) {return cols.ptr<std::int8_t>(x) + y;};
        // Counts of one window column (side values) under / at the level m (shifted by -128).
        auto counts = [&](const std::int8_t * c, int m, int & lt, int & eq) {
#if defined(__SSE2__)
            const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i *>(c));
            const __m128i mv = _mm_set1_epi8(static_cast<char>(m));
            const unsigned l = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmplt_epi8(v, mv))) & mask;
            const unsigned e = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, mv))) & mask;
            lt = kBitCount[l & 0xffu] + kBitCount[l >> 8];
            eq = kBitCount[e & 0xffu] + kBitCount[e >> 8];
#else
            lt = 0;
            eq = 0;
            for (int i = 0; i < side; ++i) {
              lt += c[i] < m;
              eq += c[i] == m;
            }
#endif
          };
        // Count of the values at level m in the window whose first column is x.
        auto window_equal = [&](int x, int m) {
#if defined(__SSE2__)
            const __m128i mv = _mm_set1_epi8(static_cast<char>(m));
            __m128i acc = _mm_setzero_si128();
            for (int j = 0; j < side; ++j) {
              const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i *>(column(x + j)));
              acc = _mm_sub_epi8(acc, _mm_cmpeq_epi8(v, mv));  // +1 per equal value (at most 15)
            }
            acc = _mm_and_si128(acc, lane_mask);
            const __m128i sums = _mm_sad_epu8(acc, _mm_setzero_si128());
            return _mm_cvtsi128_si32(sums) + _mm_extract_epi16(sums, 4);
#else
            int equal = 0;
            for (int j = 0; j < side; ++j) {
              const std::int8_t * c = column(x + j);
              for (int i = 0; i < side; ++i) {
                equal += c[i] == m;
              }
            }
            return equal;
#endif
          };
        // Count of the values under level m in the window whose first column is x.
        auto window_below = [&](int x, int m) {
            int below = 0;
            for (int j = 0; j < side; ++j) {
              int lt = 0;
              int eq = 0;
              counts(column(x + j), m, lt, eq);
              below += lt;
            }
            return below;
          };
        std::uint8_t * out = dst.ptr<std::uint8_t>(y);
        int m = static_cast<int>(src.at<std::uint8_t>(y, 0)) - 128;
        int below = window_below(0, m);
        int equal = window_equal(0, m);
        for (int x = 0; x < src.cols; ++x) {
          if (x > 0) {
            int lt_out = 0;
            int eq_out = 0;
            int lt_in = 0;
            int eq_in = 0;
            counts(column(x - 1), m, lt_out, eq_out);
            counts(column(x + side - 1), m, lt_in, eq_in);
            below += lt_in - lt_out;
            equal += eq_in - eq_out;
          }
          while (below > rank) {  // the median is under m
            --m;
            equal = window_equal(x, m);
            below -= equal;
          }
          while (below + equal <= rank) {  // the median is above m
            ++m;
            below += equal;
            equal = window_equal(x, m);
          }
          out[x] = static_cast<std::uint8_t>(m + 128);
        }
      }
    });
  return dst;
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
  /// side -> median-filtered q; grown by median() only, under the owner's lock (entries never
  /// move, so a reference handed out stays valid while others are added).
  std::map<int, cv::Mat> medians;

  ChannelPrep(const cv::Mat & image, Channel channel)
  : sum(detail::pooled()), sqsum(detail::pooled()), q(detail::pooled())
  {
    img = channel == Channel::kDepth ? fill_missing(image) : image;
    cv::integral(img, sum, sqsum, CV_64F, CV_64F);
    if (channel == Channel::kDepth) {
      double dmax = 0.0;
      cv::minMaxLoc(img, &dmin, &dmax);
      step = std::max((dmax - dmin) / 255.0, 1e-9);
      img.convertTo(q, CV_8U, 1.0 / step, -dmin / step);
    }
  }

  /// The median filter of the quantised depth with a square window of `side` (computed on the
  /// first call).
  const cv::Mat & median(int side)
  {
    auto it = medians.find(side);
    if (it != medians.end()) {
      return it->second;
    }
    cv::Mat m = detail::pooled();
    // The same values either way; cv::medianBlur is the faster up to side 5, the level tracking
    // of median_filter_u8 (about 3x) from side 7 on depth images.
    if (side <= 5) {
      cv::medianBlur(q, m, side);
    } else {
      m = median_filter_u8(q, side);
    }
    return medians.emplace(side, m).first->second;
  }
};

/// The template-independent half of the NCC for one template size over a rectangle of template
/// positions (top-left coordinates), shared by every template of that size on the channel.
/// Intensity / gradient: inv_norm = 1 / sqrt(sum (w - mean w)^2), 0 where the image patch is
/// flat. Depth: median = the image patch's median, inv_norm = 1 / sqrt(sum (w - median)^2), 0
/// where the patch's standard deviation is below min_depth_std.
struct SizeNorm
{
  cv::Rect rect;
  cv::Mat inv_norm;  ///< CV_64F, rect.size()
  cv::Mat median;    ///< CV_64F, rect.size(); depth only
};

/// Fills out.inv_norm (and out.median for depth), already allocated to out.rect's size.
/// `qmedian`: prep's median filter of the template's side (depth with DepthMedian::kQuantised).
MANTIS_INLINE_BODY void fill_size_norm_body(const ChannelPrep & prep, Channel channel, cv::Size tsize,
  double min_depth_std, DepthMedian median, const cv::Mat * qmedian, SizeNorm & out)
{
  // Row by row in branch-free loops the compiler vectorises, the square roots by cv::sqrt
  // (correctly rounded like std::sqrt, so the values are those of the scalar formulas).
  const cv::Rect rect = out.rect;
  const bool depth = channel == Channel::kDepth;
  const double n = static_cast<double>(tsize.area());
  const cv::Mat * qmed = depth && median == DepthMedian::kQuantised ? qmedian : nullptr;
  const int half = tsize.width / 2;
  const int w = rect.width;
  std::vector<double> wv(static_cast<std::size_t>(w));
  std::vector<double> ok(static_cast<std::size_t>(w));
  cv::Mat wv_row(1, w, CV_64F, wv.data());
  for (int j = 0; j < rect.height; ++j) {
    const int y = rect.y + j;
    const double * s0 = prep.sum.ptr<double>(y) + rect.x;
    const double * s1 = prep.sum.ptr<double>(y + tsize.height) + rect.x;
    const double * q0 = prep.sqsum.ptr<double>(y) + rect.x;
    const double * q1 = prep.sqsum.ptr<double>(y + tsize.height) + rect.x;
    const int tw = tsize.width;
    double * inv = out.inv_norm.ptr<double>(j);
    if (!depth) {
      for (int i = 0; i < w; ++i) {
        const double s = s1[i + tw] - s0[i + tw] - s1[i] + s0[i];
        const double s2 = q1[i + tw] - q0[i + tw] - q1[i] + q0[i];
        const double v = s2 - s * s / n;
        const bool good = !(v < 1e-10 * n);
        ok[static_cast<std::size_t>(i)] = good ? 1.0 : 0.0;
        wv[static_cast<std::size_t>(i)] = good ? v : 1.0;
      }
      cv::sqrt(wv_row, wv_row);
      for (int i = 0; i < w; ++i) {
        inv[i] = ok[static_cast<std::size_t>(i)] != 0.0 ? 1.0 / wv[static_cast<std::size_t>(i)] : 0.0;
      }
      continue;
    }
    double * med = out.median.ptr<double>(j);
    if (qmed == nullptr) {
      for (int i = 0; i < w; ++i) {
        const int x = rect.x + i;
        const double s = s1[i + tw] - s0[i + tw] - s1[i] + s0[i];
        const double s2 = q1[i + tw] - q0[i + tw] - q1[i] + q0[i];
        const double var = s2 / n - (s / n) * (s / n);
        if (var < min_depth_std * min_depth_std) {
          inv[i] = 0.0;
          med[i] = 0.0;
          continue;
        }
        const cv::Mat win = prep.img(cv::Rect(x, y, tsize.width, tsize.height)).clone();
        const double m = median_of(std::vector<float>(win.begin<float>(), win.end<float>()));
        const double w2 = s2 - 2.0 * m * s + n * m * m;
        med[i] = m;
        inv[i] = w2 > 0.0 ? 1.0 / std::sqrt(w2) : 0.0;
      }
      continue;
    }
    const std::uint8_t * qrow = qmed->ptr<std::uint8_t>(y + half) + rect.x + half;
    const double min_var = min_depth_std * min_depth_std;
    for (int i = 0; i < w; ++i) {
      const double s = s1[i + tw] - s0[i + tw] - s1[i] + s0[i];
      const double s2 = q1[i + tw] - q0[i + tw] - q1[i] + q0[i];
      const double var = s2 / n - (s / n) * (s / n);
      const double m = prep.dmin + prep.step * qrow[i];
      const double w2 = s2 - 2.0 * m * s + n * m * m;
      const bool good = !(var < min_var) && w2 > 0.0;
      med[i] = var < min_var ? 0.0 : m;
      ok[static_cast<std::size_t>(i)] = good ? 1.0 : 0.0;
      wv[static_cast<std::size_t>(i)] = good ? w2 : 1.0;
    }
    cv::sqrt(wv_row, wv_row);
    for (int i = 0; i < w; ++i) {
      inv[i] = ok[static_cast<std::size_t>(i)] != 0.0 ? 1.0 / wv[static_cast<std::size_t>(i)] : 0.0;
    }
  }
}

MANTIS_DISPATCHED(fill_size_norm, (const ChannelPrep & prep, Channel channel, cv::Size tsize,
  double min_depth_std, DepthMedian median, const cv::Mat * qmedian, SizeNorm & out),
  (prep, channel, tsize, min_depth_std, median, qmedian, out))

/// Per-thread scratch memory that outlives a call (the pool's threads persist), so the large
/// temporary maps of every entry and level reuse the same pages instead of fresh allocations.
float * scratch(int slot, std::size_t n)
{
  thread_local std::vector<float> buffers[4];
  auto & b = buffers[slot];
  if (b.size() < n) {
    b.resize(n);
  }
  return b.data();
}

#if defined(MANTIS_DETECTION_X86_DISPATCH)
/// Largest kernel side of the fast correlation.
constexpr int kMaxFastKernel = 11;

/// dst(y, x) = sum over the kernel's nonzero coefficients c_k (row-major order) of
/// c_k * src(y + i_k, x + j_k), accumulated from 0 by one fused multiply-add per coefficient --
/// what cv::filter2D's AVX2/FMA code computes for each output (there: one 8-pixel vector and
/// one accumulator at a time; here four vectors with four independent accumulators, so the
/// FMA latency no longer bounds the loop, and only the valid positions).
__attribute__((target("avx2,fma")))
void correlate_avx2(const float * src, std::size_t src_step, int rows, int cols, const std::ptrdiff_t * offsets,
  const float * coeffs, int nz, float * dst, std::size_t dst_step)
{
  for (int y = 0; y < rows; ++y) {
    const float * s = src + static_cast<std::size_t>(y) * src_step;
    float * d = dst + static_cast<std::size_t>(y) * dst_step;
    int x = 0;
    for (; x + 32 <= cols; x += 32) {
      __m256 a0 = _mm256_setzero_ps();
      __m256 a1 = _mm256_setzero_ps();
      __m256 a2 = _mm256_setzero_ps();
      __m256 a3 = _mm256_setzero_ps();
      for (int k = 0; k < nz; ++k) {
        const float * p = s + offsets[k] + x;
        const __m256 f = _mm256_broadcast_ss(coeffs + k);
        a0 = _mm256_fmadd_ps(_mm256_loadu_ps(p), f, a0);
        a1 = _mm256_fmadd_ps(_mm256_loadu_ps(p + 8), f, a1);
        a2 = _mm256_fmadd_ps(_mm256_loadu_ps(p + 16), f, a2);
        a3 = _mm256_fmadd_ps(_mm256_loadu_ps(p + 24), f, a3);
      }
      _mm256_storeu_ps(d + x, a0);
      _mm256_storeu_ps(d + x + 8, a1);
      _mm256_storeu_ps(d + x + 16, a2);
      _mm256_storeu_ps(d + x + 24, a3);
    }
    for (; x + 8 <= cols; x += 8) {
      __m256 a0 = _mm256_setzero_ps();
      for (int k = 0; k < nz; ++k) {
        a0 = _mm256_fmadd_ps(_mm256_loadu_ps(s + offsets[k] + x), _mm256_broadcast_ss(coeffs + k), a0);
      }
      _mm256_storeu_ps(d + x, a0);
    }
    for (; x < cols; ++x) {
      float a = 0.0f;
      for (int k = 0; k < nz; ++k) {
        a = std::fma(s[offsets[k] + x], coeffs[k], a);
      }
      d[x] = a;
    }
  }
}

/// correlate_avx2 at twice the width (16-float vectors, four accumulators): per output the same
/// fused multiply-adds in the same order, so the same values; blocks of 64 and 32 outputs, the
/// last up to 31 in masked 16-float vectors. Used where the CPU has AVX-512F.
__attribute__((target("avx512f,avx2,fma")))
void correlate_avx512(const float * src, std::size_t src_step, int rows, int cols, const std::ptrdiff_t * offsets,
  const float * coeffs, int nz, float * dst, std::size_t dst_step)
{
  for (int y = 0; y < rows; ++y) {
    const float * s = src + static_cast<std::size_t>(y) * src_step;
    float * d = dst + static_cast<std::size_t>(y) * dst_step;
    int x = 0;
    for (; x + 64 <= cols; x += 64) {
      __m512 a0 = _mm512_setzero_ps();
      __m512 a1 = _mm512_setzero_ps();
      __m512 a2 = _mm512_setzero_ps();
      __m512 a3 = _mm512_setzero_ps();
      for (int k = 0; k < nz; ++k) {
        const float * p = s + offsets[k] + x;
        const __m512 f = _mm512_set1_ps(coeffs[k]);
        a0 = _mm512_fmadd_ps(_mm512_loadu_ps(p), f, a0);
        a1 = _mm512_fmadd_ps(_mm512_loadu_ps(p + 16), f, a1);
        a2 = _mm512_fmadd_ps(_mm512_loadu_ps(p + 32), f, a2);
        a3 = _mm512_fmadd_ps(_mm512_loadu_ps(p + 48), f, a3);
      }
      _mm512_storeu_ps(d + x, a0);
      _mm512_storeu_ps(d + x + 16, a1);
      _mm512_storeu_ps(d + x + 32, a2);
      _mm512_storeu_ps(d + x + 48, a3);
    }
    for (; x + 32 <= cols; x += 32) {
      __m512 a0 = _mm512_setzero_ps();
      __m512 a1 = _mm512_setzero_ps();
      for (int k = 0; k < nz; ++k) {
        const float * p = s + offsets[k] + x;
        const __m512 f = _mm512_set1_ps(coeffs[k]);
        a0 = _mm512_fmadd_ps(_mm512_loadu_ps(p), f, a0);
        a1 = _mm512_fmadd_ps(_mm512_loadu_ps(p + 16), f, a1);
      }
      _mm512_storeu_ps(d + x, a0);
      _mm512_storeu_ps(d + x + 16, a1);
    }
    // The last (up to 31) outputs: masked 16-float vectors (masked lanes neither load nor store).
    for (; x < cols; x += 16) {
      const int left = std::min(16, cols - x);
      const __mmask16 m = static_cast<__mmask16>((1u << left) - 1u);
      __m512 a0 = _mm512_setzero_ps();
      for (int k = 0; k < nz; ++k) {
        a0 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, s + offsets[k] + x), _mm512_set1_ps(coeffs[k]), a0);
      }
      _mm512_mask_storeu_ps(d + x, m, a0);
    }
  }
}

void correlate_fast(const float * src, std::size_t src_step, int rows, int cols, const std::ptrdiff_t * offsets,
  const float * coeffs, int nz, float * dst, std::size_t dst_step)
{
  if (isa_level() == 2) {
    correlate_avx512(src, src_step, rows, cols, offsets, coeffs, nz, dst, dst_step);
  } else {
    correlate_avx2(src, src_step, rows, cols, offsets, coeffs, nz, dst, dst_step);
  }
}
#endif

/// cv::filter2D of `src` with `kernel` (anchor at the top-left, BORDER_CONSTANT 0), valid part
/// only: `dst` (CV_32F, src.rows - kernel.rows + 1 by src.cols - kernel.cols + 1, may be a header on
/// scratch memory) gets dst(y, x) = sum_ij kernel(i, j) src(y + i, x + j).
void correlate_valid(const cv::Mat & src, const cv::Mat & kernel, cv::Mat & dst)
{
#if defined(MANTIS_DETECTION_X86_DISPATCH)
  // The fast path is taken only where it reproduces cv::filter2D bit for bit (OpenCV's direct
  // AVX2/FMA code on a CPU with both; kernels up to 11 x 11, larger ones go to its DFT), checked
  // once on random inputs of the sizes used here.
  static const bool fast = [] {
      if (isa_level() == 0) {
        return false;
      }
      cv::RNG rng(20261213);
      for (int side = 3; side <= kMaxFastKernel; side += 2) {
        for (const cv::Size out : {cv::Size(1, 1), cv::Size(7, 3), cv::Size(45, 6), cv::Size(301, 55)}) {
          cv::Mat a(out.height + side - 1, out.width + side - 1, CV_32F);
          rng.fill(a, cv::RNG::UNIFORM, -1.0, 1.0);
          cv::Mat k(side, side, CV_32F);
          rng.fill(k, cv::RNG::UNIFORM, -1.0, 1.0);
          k.at<float>(side / 2, 1) = 0.0f;
          cv::Mat ref;
          cv::filter2D(a, ref, CV_32F, k, cv::Point(0, 0), 0.0, cv::BORDER_CONSTANT);
          std::vector<std::ptrdiff_t> offsets;
          std::vector<float> coeffs;
          for (int i = 0; i < side; ++i) {
            for (int j = 0; j < side; ++j) {
              if (k.at<float>(i, j) != 0.0f) {
                offsets.push_back(static_cast<std::ptrdiff_t>(i) * a.cols + j);
                coeffs.push_back(k.at<float>(i, j));
              }
            }
          }
          cv::Mat mine(out, CV_32F);
          correlate_fast(a.ptr<float>(), a.cols, out.height, out.width, offsets.data(), coeffs.data(),
            static_cast<int>(coeffs.size()), mine.ptr<float>(), mine.cols);
          for (int y = 0; y < out.height; ++y) {
            if (std::memcmp(mine.ptr<float>(y), ref.ptr<float>(y), sizeof(float) * static_cast<std::size_t>(out.width)) != 0) {
              return false;
            }
          }
        }
      }
      return true;
    }();
  if (fast && kernel.rows <= kMaxFastKernel && kernel.cols <= kMaxFastKernel) {
    std::vector<std::ptrdiff_t> offsets;
    std::vector<float> coeffs;
    const std::size_t step = src.step1();
    for (int i = 0; i < kernel.rows; ++i) {
      for (int j = 0; j < kernel.cols; ++j) {
        const float c = kernel.at<float>(i, j);
        if (c != 0.0f) {
          offsets.push_back(static_cast<std::ptrdiff_t>(i * step) + j);
          coeffs.push_back(c);
        }
      }
    }
    correlate_fast(src.ptr<float>(), step, dst.rows, dst.cols, offsets.data(), coeffs.data(),
      static_cast<int>(coeffs.size()), dst.ptr<float>(), dst.step1());
    return;
  }
#endif
  cv::Mat full(src.size(), CV_32F, scratch(0, src.total()));
  cv::filter2D(src, full, CV_32F, kernel, cv::Point(0, 0), 0.0, cv::BORDER_CONSTANT);
  full(cv::Rect(0, 0, dst.cols, dst.rows)).copyTo(dst);
}

/// The NCC from the correlation `c` of the centred template with the image, per position:
/// intensity / gradient c * inv_norm * inv_t clamped to [-1, 1]; depth (c - median * t_sum) *
/// inv_norm * inv_t.
MANTIS_INLINE_BODY void finish_ncc_row_body(bool depth, const float * c, const double * inv, const double * median,
  double inv_t, double t_sum, int n, float * r)
{
  if (!depth) {
    for (int x = 0; x < n; ++x) {
      r[x] = static_cast<float>(std::clamp(c[x] * inv[x] * inv_t, -1.0, 1.0));
    }
  } else {
    for (int x = 0; x < n; ++x) {
      r[x] = static_cast<float>((c[x] - median[x] * t_sum) * inv[x] * inv_t);
    }
  }
}

MANTIS_DISPATCHED(finish_ncc_row, (bool depth, const float * c, const double * inv, const double * median,
  double inv_t, double t_sum, int n, float * r), (depth, c, inv, median, inv_t, t_sum, n, r))

/// Raw NCC of `templ` at the template positions `rect` (inside norm.rect): correlation of the
/// centred template with the image patch (direct filtering; no DFT for these small templates),
/// then the size's normalisation. `result` (rect.size(), CV_32F; may be a header on scratch
/// memory) receives the NCC.
void ncc_rect(const ChannelPrep & prep, const SizeNorm & norm, const cv::Mat & templ, Channel channel,
  cv::Rect rect, cv::Mat & result)
{
  double centre = 0.0;
  if (channel == Channel::kDepth) {
    std::vector<float> tv(templ.begin<float>(), templ.end<float>());
    centre = median_of(tv);
  } else {
    centre = cv::mean(templ)[0];
  }
  const cv::Mat t0 = templ - static_cast<float>(centre);
  const double t_norm = std::sqrt(t0.dot(t0));
  if (!(t_norm > 0.0)) {
    result.setTo(0.0f);
    return;
  }
  const double inv_t = 1.0 / t_norm;
  const double t_sum = cv::sum(t0)[0];
  const cv::Mat roi = prep.img(cv::Rect(rect.x, rect.y, rect.width + templ.cols - 1, rect.height + templ.rows - 1));
  cv::Mat cross(rect.size(), CV_32F, scratch(3, rect.area()));
  correlate_valid(roi, t0, cross);
  const int dx = rect.x - norm.rect.x;
  const int dy = rect.y - norm.rect.y;
  const bool depth = channel == Channel::kDepth;
  for (int y = 0; y < rect.height; ++y) {
    finish_ncc_row(depth, cross.ptr<float>(y), norm.inv_norm.ptr<double>(y + dy) + dx,
      depth ? norm.median.ptr<double>(y + dy) + dx : nullptr, inv_t, t_sum, rect.width, result.ptr<float>(y));
  }
}

struct SizeKey
{
  int channel;
  int w;
  int h;
  bool operator<(const SizeKey & o) const
  {
    return std::tie(channel, w, h) < std::tie(o.channel, o.w, o.h);
  }
};

/// Per-thread double buffers (norm maps) that outlive a call, one per slot.
double * scratch_d(std::size_t slot, std::size_t n)
{
  thread_local std::vector<std::vector<double>> buffers;
  if (buffers.size() <= slot) {
    buffers.resize(slot + 1);
  }
  auto & b = buffers[slot];
  if (b.size() < n) {
    b.resize(n);
  }
  return b.data();
}

}  // namespace

struct ChannelCache::Impl
{
  ChannelImages channels;
  std::mutex mutex;
  std::map<int, std::unique_ptr<ChannelPrep>> preps;  ///< channel -> preparation
};

ChannelCache::ChannelCache(const ChannelImages & channels)
: impl_(std::make_unique<Impl>())
{
  impl_->channels = channels;
}

ChannelCache::~ChannelCache() = default;

const ChannelImages & ChannelCache::channels() const
{
  return impl_->channels;
}

void ChannelCache::add_no_return(const cv::Mat & no_return)
{
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  ChannelImages & c = impl_->channels;
  if (!c.no_return.empty() || no_return.type() != CV_32FC1 || no_return.size() != c.intensity.size()) {
    throw std::invalid_argument("ChannelCache::add_no_return: the images have a no-return channel, or the mask is "
      "not CV_32FC1 of their size");
  }
  c.no_return = no_return;
}

struct ResponseEngine::Impl
{
  std::unique_ptr<ChannelCache> owned;  ///< when built from channel images alone
  const ChannelImages & channels;
  const PatchDictionary & dict;
  std::map<int, const ChannelPrep *> preps;        ///< channel -> preparation
  std::map<int, const cv::Mat *> depth_medians;    ///< template side -> median-filtered depth

  Impl(const ChannelImages & c, const PatchDictionary & d)
  : owned(std::make_unique<ChannelCache>(c)), channels(owned->channels()), dict(d)
  {
    prepare(*owned);
  }

  Impl(ChannelCache & cache, const PatchDictionary & d)
  : channels(cache.channels()), dict(d)
  {
    prepare(cache);
  }

  /// The preparations of every channel the dictionary uses (integral images, depth medians per
  /// side) from the cache, computing those it lacks; afterwards the engine reads only what it
  /// holds pointers to, so engines on one cache may run concurrently.
  void prepare(ChannelCache & cache)
  {
    ChannelCache::Impl & c = *cache.impl_;
    const std::lock_guard<std::mutex> lock(c.mutex);
    for (const auto & e : dict.entries) {
      if (channels.get(e.channel).empty()) {
        throw std::invalid_argument(std::string("response_maps: dictionary uses a channel the image lacks (") +
          channel_name(e.channel) + ")");
      }
      const int ch = static_cast<int>(e.channel);
      auto & prep = c.preps[ch];
      if (!prep) {
        prep = std::make_unique<ChannelPrep>(channels.get(e.channel), e.channel);
      }
      preps[ch] = prep.get();
      if (e.channel == Channel::kDepth && depth_medians.count(e.patch.cols) == 0) {
        depth_medians[e.patch.cols] = &prep->median(e.patch.cols);
      }
    }
  }

  /// Computes the response map of every entry k over the template positions `rects[k]` (empty =
  /// none) and hands it to `use(k, map)` (from the worker threads, entries in parallel; the map is
  /// scratch memory, valid during the call only).
  template<class Use>
  void for_each_map(const std::vector<cv::Rect> & rects, const Use & use) const
  {
    // One normalisation per (channel, template size) over the union of its entries' rects, in
    // this thread's reusable buffers.
    std::map<SizeKey, cv::Rect> norm_rects;
    for (std::size_t k = 0; k < dict.entries.size(); ++k) {
      const auto & e = dict.entries[k];
      if (rects[k].area() <= 0) {
        continue;
      }
      const SizeKey key{static_cast<int>(e.channel), e.patch.cols, e.patch.rows};
      auto it = norm_rects.find(key);
      if (it == norm_rects.end()) {
        norm_rects.emplace(key, rects[k]);
      } else {
        it->second |= rects[k];
      }
    }
    std::vector<SizeKey> keys;
    std::vector<SizeNorm> norms;
    for (const auto & [key, r] : norm_rects) {
      keys.push_back(key);
      SizeNorm nm;
      nm.rect = r;
      nm.inv_norm = cv::Mat(r.size(), CV_64F, scratch_d(2 * norms.size(), r.area()));
      if (key.channel == static_cast<int>(Channel::kDepth)) {
        nm.median = cv::Mat(r.size(), CV_64F, scratch_d(2 * norms.size() + 1, r.area()));
      }
      norms.push_back(nm);
    }
    cv::parallel_for_(cv::Range(0, static_cast<int>(keys.size())), [&](const cv::Range & range) {
        for (int i = range.start; i < range.end; ++i) {
          const SizeKey & key = keys[static_cast<std::size_t>(i)];
          const bool depth = key.channel == static_cast<int>(Channel::kDepth);
          fill_size_norm(*preps.at(key.channel), static_cast<Channel>(key.channel), cv::Size(key.w, key.h),
            0.003, DepthMedian::kQuantised, depth ? depth_medians.at(key.w) : nullptr,
            norms[static_cast<std::size_t>(i)]);
        }
      });
    std::map<SizeKey, const SizeNorm *> norm_of;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      norm_of[keys[i]] = &norms[i];
    }
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(kNeighbourhood, kNeighbourhood));
    cv::parallel_for_(cv::Range(0, static_cast<int>(dict.entries.size())), [&](const cv::Range & range) {
        for (int k = range.start; k < range.end; ++k) {
          const auto & e = dict.entries[static_cast<std::size_t>(k)];
          const cv::Rect & r = rects[static_cast<std::size_t>(k)];
          if (r.area() <= 0) {
            continue;
          }
          const SizeKey key{static_cast<int>(e.channel), e.patch.cols, e.patch.rows};
          cv::Mat raw(r.size(), CV_32F, scratch(1, r.area()));
          ncc_rect(*preps.at(key.channel), *norm_of.at(key), e.patch, e.channel, r, raw);
          cv::Mat map(r.size(), CV_32F, scratch(2, r.area()));
          cv::dilate(raw, map, kernel);
          use(k, map);
        }
      });
  }
};

namespace
{

/// Template positions of entry `e` on a channel image of `size`: all of them.
cv::Rect all_positions(const PatchEntry & e, cv::Size size)
{
  return cv::Rect(0, 0, std::max(0, size.width - e.patch.cols + 1), std::max(0, size.height - e.patch.rows + 1));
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
  ChannelPrep prep(image, channel);
  const cv::Mat * qmedian = channel == Channel::kDepth ? &prep.median(templ.cols) : nullptr;
  const cv::Rect rect(0, 0, image.cols - templ.cols + 1, image.rows - templ.rows + 1);
  SizeNorm norm;
  norm.rect = rect;
  norm.inv_norm.create(rect.size(), CV_64F);
  if (channel == Channel::kDepth) {
    norm.median.create(rect.size(), CV_64F);
  }
  fill_size_norm(prep, channel, templ.size(), min_depth_std, median, qmedian, norm);
  cv::Mat result(rect.size(), CV_32F);
  ncc_rect(prep, norm, templ, channel, rect, result);
  return result;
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
  std::vector<cv::Rect> rects;
  for (const auto & e : dict.entries) {
    rects.push_back(all_positions(e, channels.intensity.size()));
  }
  std::vector<cv::Mat> maps(dict.entries.size());
  const ResponseEngine::Impl engine(channels, dict);
  engine.for_each_map(rects, [&maps](int k, const cv::Mat & m) {
      m.copyTo(maps[static_cast<std::size_t>(k)]);
    });
  return maps;
}

ResponseEngine::ResponseEngine(const ChannelImages & channels, const PatchDictionary & dict)
: impl_(std::make_unique<Impl>(channels, dict))
{
}

ResponseEngine::ResponseEngine(ChannelCache & cache, const PatchDictionary & dict)
: impl_(std::make_unique<Impl>(cache, dict))
{
}

ResponseEngine::~ResponseEngine() = default;

std::vector<float> window_features(const ChannelImages & channels, const PatchDictionary & dict,
  const std::vector<cv::Point> & windows)
{
  return ResponseEngine(channels, dict).window_features(windows);
}

std::vector<float> ResponseEngine::window_features(const std::vector<cv::Point> & windows) const
{
  std::vector<float> out;
  window_features(windows.data(), windows.size(), out);
  return out;
}

void ResponseEngine::window_features(const cv::Point * windows, std::size_t n, std::vector<float> & out) const
{
  const ChannelImages & channels = impl_->channels;
  const PatchDictionary & dict = impl_->dict;
  out.assign(n * dict.entries.size(), 0.0f);
  if (n == 0) {
    return;
  }
  cv::Rect region(windows[0], cv::Size(1, 1));
  for (std::size_t i = 0; i < n; ++i) {
    region |= cv::Rect(windows[i], cv::Size(1, 1));
  }
  std::vector<cv::Rect> rects;
  for (const auto & e : dict.entries) {
    // A window with top-left w samples this entry's map at w + offset; the max filter reads
    // kNeighbourhoodRadius further on every side.
    const cv::Rect need(region.x + e.offset.x - kNeighbourhoodRadius, region.y + e.offset.y - kNeighbourhoodRadius,
      region.width + 2 * kNeighbourhoodRadius, region.height + 2 * kNeighbourhoodRadius);
    rects.push_back(need & all_positions(e, channels.intensity.size()));
  }
  impl_->for_each_map(rects, [&](int k, const cv::Mat & m) {
      const cv::Rect & r = rects[static_cast<std::size_t>(k)];
      const cv::Point off = dict.entries[static_cast<std::size_t>(k)].offset - r.tl();
      float * col = out.data() + static_cast<std::size_t>(k) * n;
      for (std::size_t i = 0; i < n; ++i) {
        const int x = windows[i].x + off.x;
        const int y = windows[i].y + off.y;
        col[i] = (x >= 0 && y >= 0 && x < m.cols && y < m.rows) ? m.at<float>(y, x) : 0.0f;
      }
    });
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
