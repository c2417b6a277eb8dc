#include <mantis_scanner/stripe.hpp>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mantis_scanner
{

const char * to_string(RowStatus status)
{
  switch (status) {
    case RowStatus::kFound: return "found";
    case RowStatus::kNoPeak: return "no_peak";
    case RowStatus::kCompeting: return "competing_peaks";
    case RowStatus::kBlooming: return "blooming";
    case RowStatus::kTooWide: return "too_wide";
    case RowStatus::kOutsideRoi: return "outside_roi";
  }
  return "unknown";
}

void StripeParams::validate() const
{
  auto fail = [](const std::string & what) {
      throw std::invalid_argument("StripeParams." + what);
    };
  if (window_half_width < 1 || window_half_width > 64) {fail("window_half_width must be in [1, 64]");}
  if (!(min_contrast > 0.0) || min_contrast > 255.0) {fail("min_contrast must be in (0, 255]");}
  if (!(centroid_threshold >= 0.0 && centroid_threshold < 1.0)) {fail("centroid_threshold must be in [0, 1)");}
  if (background_offset_px < 1 || background_offset_px > 200) {fail("background_offset_px must be in [1, 200]");}
  if (!(competing_peak_ratio > 0.0 && competing_peak_ratio <= 1.0)) {
    fail("competing_peak_ratio must be in (0, 1]");
  }
  if (competing_exclusion_px < 1) {fail("competing_exclusion_px must be >= 1");}
  if (saturation_level < 1 || saturation_level > 255) {fail("saturation_level must be in [1, 255]");}
  if (max_saturated_run < 1) {fail("max_saturated_run must be >= 1");}
  if (!(max_width_px > 0.0)) {fail("max_width_px must be > 0");}
  if (!(fallback_min_contrast > 0.0) || fallback_min_contrast > 255.0) {
    fail("fallback_min_contrast must be in (0, 255]");
  }
  if (tophat_width_px < 0 || (tophat_width_px > 0 && (tophat_width_px < 3 || tophat_width_px % 2 == 0))) {
    fail("tophat_width_px must be 0 or an odd number >= 3");
  }
}

void StripeProfile::resize(int rows)
{
  const size_t n = static_cast<size_t>(rows);
  column.assign(n, std::numeric_limits<float>::quiet_NaN());
  contrast.assign(n, 0.0f);
  width.assign(n, 0.0f);
  peak.assign(n, 0.0f);
  status.assign(n, RowStatus::kNoPeak);
}

int StripeProfile::found_count() const
{
  return static_cast<int>(std::count(status.begin(), status.end(), RowStatus::kFound));
}

StripeExtractor::StripeExtractor(const StripeParams & params)
: params_(params)
{
  params_.validate();
}

namespace
{

// Laser channel of columns [a, b) of one row into raw[a..b).
inline void channel_row(const cv::Mat & frame, int y, LaserChannel ch, int a, int b, std::uint8_t * raw)
{
  if (frame.channels() == 1) {
    const std::uint8_t * p = frame.ptr<std::uint8_t>(y);
    std::copy(p + a, p + b, raw + a);
    return;
  }
  const std::uint8_t * p = frame.ptr<std::uint8_t>(y);
  switch (ch) {
    case LaserChannel::kBlue:
    case LaserChannel::kGreen:
    case LaserChannel::kRed: {
        const int off = ch == LaserChannel::kBlue ? 0 : (ch == LaserChannel::kGreen ? 1 : 2);
        for (int x = a; x < b; ++x) {
          raw[x] = p[3 * x + off];
        }
        break;
      }
    case LaserChannel::kGray:
      for (int x = a; x < b; ++x) {
        raw[x] = static_cast<std::uint8_t>((p[3 * x] + 2 * p[3 * x + 1] + p[3 * x + 2] + 2) >> 2);
      }
      break;
    case LaserChannel::kGreenExcess:
    case LaserChannel::kRedExcess: {
        const int main = ch == LaserChannel::kGreenExcess ? 1 : 2;
        const int o1 = 0;  // blue is always one of the two others
        const int o2 = ch == LaserChannel::kGreenExcess ? 2 : 1;
        for (int x = a; x < b; ++x) {
          const int v = 2 * p[3 * x + main] - p[3 * x + o1] - p[3 * x + o2];
          raw[x] = static_cast<std::uint8_t>(v > 0 ? (v >> 1) : 0);
        }
        break;
      }
  }
}

inline std::uint8_t range_max(const std::uint8_t * s, int a, int b)
{
  std::uint8_t m = 0;
  for (int x = a; x < b; ++x) {
    m = std::max(m, s[x]);
  }
  return m;
}

}  // namespace

// A CV_8UC1 frame (monochrome camera, often behind a laser filter) is its own laser channel,
// whatever `channel` says.
void StripeExtractor::check_frame(const cv::Mat & frame) const
{
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3)) {
    throw std::invalid_argument("StripeExtractor: frame must be a non-empty CV_8UC1 or CV_8UC3 image");
  }
  if (!background_.empty() && background_.size() != frame.size()) {
    throw std::invalid_argument("StripeExtractor: frame size differs from the ambient/background size");
  }
}

void StripeExtractor::set_ambient(const cv::Mat & ambient)
{
  if (ambient.empty()) {
    background_.release();
    background_acc_.release();
    ambient_bgr_.release();
    return;
  }
  if (ambient.depth() != CV_8U || (ambient.channels() != 1 && ambient.channels() != 3)) {
    throw std::invalid_argument("StripeExtractor::set_ambient: expected CV_8UC1 or CV_8UC3");
  }
  cv::Mat bg(ambient.size(), CV_8UC1);
  for (int y = 0; y < ambient.rows; ++y) {
    channel_row(ambient, y, params_.channel, 0, ambient.cols, bg.ptr<std::uint8_t>(y));
  }
  background_ = bg;
  background_acc_.release();
  if (ambient.channels() == 3) {
    ambient_bgr_ = ambient.clone();
  } else {
    ambient_bgr_.release();
  }
}

void StripeExtractor::update_running_background(
  const cv::Mat & frame, const StripeProfile & profile, float alpha, int exclusion_px)
{
  if (!(alpha > 0.0f && alpha <= 1.0f)) {
    throw std::invalid_argument("update_running_background: alpha must be in (0, 1]");
  }
  if (profile.rows() != frame.rows) {
    throw std::invalid_argument("update_running_background: profile rows differ from frame rows");
  }
  check_frame(frame);
  ambient_bgr_.release();   // the background now follows the frames' laser channel only
  std::vector<std::uint8_t> raw(static_cast<size_t>(frame.cols));
  const bool init = background_acc_.empty();
  if (init) {
    background_acc_.create(frame.size(), CV_32FC1);
  }
  for (int y = 0; y < frame.rows; ++y) {
    channel_row(frame, y, params_.channel, 0, frame.cols, raw.data());
    float * acc = background_acc_.ptr<float>(y);
    const bool has = profile.found(y);
    const float c = profile.column[static_cast<size_t>(y)];
    for (int x = 0; x < frame.cols; ++x) {
      if (init) {
        acc[x] = raw[static_cast<size_t>(x)];
      } else if (!has || std::abs(static_cast<float>(x) - c) > static_cast<float>(exclusion_px)) {
        acc[x] += alpha * (static_cast<float>(raw[static_cast<size_t>(x)]) - acc[x]);
      }
    }
  }
  background_acc_.convertTo(background_, CV_8UC1);
}

void StripeExtractor::laser_signal(const cv::Mat & frame, cv::Mat & signal) const
{
  check_frame(frame);
  signal.create(frame.size(), CV_8UC1);
  for (int y = 0; y < frame.rows; ++y) {
    std::uint8_t * s = signal.ptr<std::uint8_t>(y);
    channel_row(frame, y, params_.channel, 0, frame.cols, s);
    if (!background_.empty()) {
      const std::uint8_t * bg = background_.ptr<std::uint8_t>(y);
      for (int x = 0; x < frame.cols; ++x) {
        s[x] = s[x] > bg[x] ? static_cast<std::uint8_t>(s[x] - bg[x]) : 0;
      }
    }
  }
}

StripeExtractor::RowResult StripeExtractor::analyse_row(
  const std::uint8_t * s, const std::uint8_t * raw, int lo, int hi, int begin, int end) const
{
  RowResult r;
  r.column = std::numeric_limits<float>::quiet_NaN();
  begin = std::max(begin, lo);
  end = std::min(end, hi);
  if (end <= begin) {
    r.status = RowStatus::kOutsideRoi;
    return r;
  }
  const std::uint8_t m = range_max(s, begin, end);
  if (m < params_.min_contrast) {
    return r;
  }
  int c0 = begin;
  while (s[c0] != m) {
    ++c0;
  }
  int c1 = c0;
  while (c1 + 1 < end && s[c1 + 1] == m) {
    ++c1;
  }
  // Local background: mean of 3 px at background_offset_px beyond each side of the peak; the
  // smaller side (the other may hold a neighbouring structure).
  const int o = params_.background_offset_px;
  auto side_mean = [&](int centre, float & out) {
      const int a = std::max(lo, centre - 1);
      const int b = std::min(hi, centre + 2);
      if (b <= a) {
        return false;
      }
      int sum = 0;
      for (int x = a; x < b; ++x) {
        sum += s[x];
      }
      out = static_cast<float>(sum) / static_cast<float>(b - a);
      return true;
    };
  float bl = 0.0f, br = 0.0f;
  const bool hl = side_mean(c0 - o, bl);
  const bool hr = side_mean(c1 + o, br);
  const float bg = hl && hr ? std::min(bl, br) : (hl ? bl : (hr ? br : 0.0f));
  const float contrast = static_cast<float>(m) - bg;
  r.peak = m;
  r.contrast = contrast;
  if (contrast < params_.min_contrast) {
    return r;
  }
  // Blooming: a long saturated run in the raw channel around the peak.
  const int cm = (c0 + c1) / 2;
  r.saturated = raw[cm] >= params_.saturation_level;
  if (r.saturated) {
    int r0 = cm, r1 = cm;
    while (r0 > lo && raw[r0 - 1] >= params_.saturation_level) {--r0;}
    while (r1 + 1 < hi && raw[r1 + 1] >= params_.saturation_level) {++r1;}
    if (r1 - r0 + 1 > params_.max_saturated_run) {
      r.status = RowStatus::kBlooming;
      return r;
    }
  }
  // FWHM with linear interpolation of the half-level crossings.
  const float half = bg + 0.5f * contrast;
  int i = c0;
  while (i > lo && s[i - 1] > half) {--i;}
  const float xl = i > lo ?
    static_cast<float>(i - 1) + (half - s[i - 1]) / static_cast<float>(s[i] - s[i - 1]) :
    static_cast<float>(i);
  int j = c1;
  while (j + 1 < hi && s[j + 1] > half) {++j;}
  const float xr = j + 1 < hi ?
    static_cast<float>(j) + (s[j] - half) / static_cast<float>(s[j] - s[j + 1]) :
    static_cast<float>(j);
  r.width = xr - xl;
  if (r.width > params_.max_width_px) {
    r.status = RowStatus::kTooWide;
    return r;
  }
  // A competing peak further away than the exclusion distance: a second maximum of comparable
  // contrast that is itself narrow (falls to half its height within max_width_px on both sides).
  // Broad bright structures (a lit surface, an edge into a bright area) do not compete.
  const int excl = params_.competing_exclusion_px + static_cast<int>(std::ceil(0.5f * r.width));
  const int left_end = std::max(begin, c0 - excl);
  const int right_begin = std::min(end, c1 + excl + 1);
  const std::uint8_t ql = range_max(s, begin, left_end);
  const std::uint8_t qr = range_max(s, right_begin, end);
  const float need = bg + static_cast<float>(params_.competing_peak_ratio) * contrast;
  auto narrow_peak_at = [&](int a, int b, std::uint8_t q) {
      // Every occurrence of the maximum q in [a, b) is tested (plateaus count once).
      const float level = bg + 0.5f * (static_cast<float>(q) - bg);
      const int w = static_cast<int>(params_.max_width_px);
      for (int x = a; x < b; ++x) {
        if (s[x] != q) {
          continue;
        }
        int l = x, rr = x;
        while (l > lo && x - l <= w && s[l] > level) {--l;}
        while (rr + 1 < hi && rr - x <= w && s[rr] > level) {++rr;}
        if (s[l] <= level && s[rr] <= level && rr - l <= w + 1) {
          return true;
        }
        while (x + 1 < b && s[x + 1] == q) {++x;}
      }
      return false;
    };
  if ((ql >= need && narrow_peak_at(begin, left_end, ql)) ||
    (qr >= need && narrow_peak_at(right_begin, end, qr)))
  {
    r.status = RowStatus::kCompeting;
    return r;
  }
  // Sub-pixel centre.
  const float thr = bg + static_cast<float>(params_.centroid_threshold) * contrast;
  bool done = false;
  if (params_.method == SubpixelMethod::kGaussian && c0 == c1 && c0 - 1 >= lo && c0 + 1 < hi) {
    const float a = static_cast<float>(s[c0 - 1]) - bg;
    const float b = static_cast<float>(s[c0]) - bg;
    const float c = static_cast<float>(s[c0 + 1]) - bg;
    if (a > 0.5f && b > 0.5f && c > 0.5f) {
      const float la = std::log(a), lb = std::log(b), lc = std::log(c);
      const float den = la - 2.0f * lb + lc;
      if (den < 0.0f) {
        const float delta = 0.5f * (la - lc) / den;
        if (std::abs(delta) <= 1.0f) {
          r.column = static_cast<float>(c0) + delta;
          done = true;
        }
      }
    }
  }
  if (!done) {
    const int w = params_.window_half_width;
    const int a = std::max(lo, c0 - w);
    const int b = std::min(hi - 1, c1 + w);
    int x0 = c0;
    while (x0 > a && s[x0 - 1] > thr) {--x0;}
    int x1 = c1;
    while (x1 < b && s[x1 + 1] > thr) {++x1;}
    float sw = 0.0f, swx = 0.0f;
    for (int x = x0; x <= x1; ++x) {
      const float wt = static_cast<float>(s[x]) - thr;
      if (wt > 0.0f) {
        sw += wt;
        swx += wt * static_cast<float>(x);
      }
    }
    r.column = sw > 0.0f ? swx / sw : 0.5f * static_cast<float>(c0 + c1);
  }
  r.status = RowStatus::kFound;
  return r;
}

namespace
{

// BGR index of a single-colour laser channel, -1 for the composite ones.
int colour_index(LaserChannel ch)
{
  switch (ch) {
    case LaserChannel::kBlue: return 0;
    case LaserChannel::kGreen: return 1;
    case LaserChannel::kRed: return 2;
    default: return -1;
  }
}

}  // namespace

void StripeExtractor::refine_saturated(const cv::Mat & frame, int y, RowResult & r) const
{
  const int li = colour_index(params_.channel);
  if (li < 0 || frame.channels() != 3 || ambient_bgr_.empty()) {
    return;
  }
  const int cols = frame.cols;
  const int c = static_cast<int>(std::lround(r.column));
  const std::uint8_t * p = frame.ptr<std::uint8_t>(y);
  const std::uint8_t * amb = ambient_bgr_.ptr<std::uint8_t>(y);
  const int o = params_.background_offset_px;
  const int sat = params_.saturation_level;
  float best_contrast = 0.0f;
  float best_column = r.column;
  for (int k = 0; k < 3; ++k) {
    if (k == li) {
      continue;
    }
    auto sig = [&](int x) {
        const int v = static_cast<int>(p[3 * x + k]) - static_cast<int>(amb[3 * x + k]);
        return static_cast<float>(v > 0 ? v : 0);
      };
    // The channel's maximum within 2 px of the laser channel's centre (the same stripe).
    int m = -1;
    float mv = -1.0f;
    for (int x = std::max(1, c - 2); x <= std::min(cols - 2, c + 2); ++x) {
      if (sig(x) > mv) {
        mv = sig(x);
        m = x;
      }
    }
    if (m < 0 || p[3 * (m - 1) + k] >= sat || p[3 * m + k] >= sat || p[3 * (m + 1) + k] >= sat) {
      continue;
    }
    // Local background as for the laser channel: the smaller 3-px side mean at +-o.
    auto side_mean = [&](int centre, float & out) {
        const int a = std::max(0, centre - 1);
        const int b = std::min(cols, centre + 2);
        if (b <= a) {
          return false;
        }
        float sum = 0.0f;
        for (int x = a; x < b; ++x) {
          sum += sig(x);
        }
        out = sum / static_cast<float>(b - a);
        return true;
      };
    float bl = 0.0f, br = 0.0f;
    const bool hl = side_mean(m - o, bl);
    const bool hr = side_mean(m + o, br);
    const float bg = hl && hr ? std::min(bl, br) : (hl ? bl : (hr ? br : 0.0f));
    const float contrast = mv - bg;
    if (contrast < static_cast<float>(params_.fallback_min_contrast) || contrast <= best_contrast) {
      continue;
    }
    const float a = sig(m - 1) - bg;
    const float b = mv - bg;
    const float cc = sig(m + 1) - bg;
    if (!(a > 0.5f && b > 0.5f && cc > 0.5f)) {
      continue;
    }
    const float la = std::log(a), lb = std::log(b), lc = std::log(cc);
    const float den = la - 2.0f * lb + lc;
    if (!(den < 0.0f)) {
      continue;
    }
    const float delta = 0.5f * (la - lc) / den;
    if (std::abs(delta) > 1.0f) {
      continue;
    }
    best_contrast = contrast;
    best_column = static_cast<float>(m) + delta;
  }
  r.column = best_column;
}

void StripeExtractor::extract(
  const cv::Mat & frame, StripeProfile & out, const std::vector<ColumnRange> * ranges, int threads) const
{
  check_frame(frame);
  if (ranges != nullptr && static_cast<int>(ranges->size()) != frame.rows) {
    throw std::invalid_argument("StripeExtractor::extract: need one column range per row");
  }
  if (out.rows() != frame.rows) {
    out.resize(frame.rows);
  }
  if (threads <= 1) {
    extract_rows(frame, out, ranges, 0, frame.rows);
  } else {
    cv::parallel_for_(cv::Range(0, frame.rows), [&](const cv::Range & r) {
        extract_rows(frame, out, ranges, r.start, r.end);
      }, threads);
  }
}

void StripeExtractor::extract_rows(
  const cv::Mat & frame, StripeProfile & out, const std::vector<ColumnRange> * ranges, int row_begin,
  int row_end) const
{
  const int cols = frame.cols;
  const int margin = std::max(params_.background_offset_px + 2, params_.window_half_width + 1);
  const bool fallback = params_.saturation_fallback && frame.channels() == 3 &&
    !ambient_bgr_.empty() && colour_index(params_.channel) >= 0;
  auto store = [&](size_t iy, RowResult rr) {
      if (fallback && rr.saturated && rr.status == RowStatus::kFound) {
        refine_saturated(frame, static_cast<int>(iy), rr);
      }
      out.column[iy] = rr.column;
      out.contrast[iy] = rr.contrast;
      out.width[iy] = rr.width;
      out.peak[iy] = rr.peak;
      out.status[iy] = rr.status;
    };
  // Top-hat mode: the rows' laser channel, minus background, minus its row-wise opening.
  cv::Mat channel, tophat;
  if (params_.tophat_width_px > 0) {
    const int n = row_end - row_begin;
    channel.create(n, cols, CV_8UC1);
    cv::Mat sig(n, cols, CV_8UC1);
    for (int y = row_begin; y < row_end; ++y) {
      std::uint8_t * c = channel.ptr<std::uint8_t>(y - row_begin);
      std::uint8_t * sg = sig.ptr<std::uint8_t>(y - row_begin);
      channel_row(frame, y, params_.channel, 0, cols, c);
      const std::uint8_t * bg = background_.empty() ? nullptr : background_.ptr<std::uint8_t>(y);
      for (int x = 0; x < cols; ++x) {
        const int v = bg ? c[x] - bg[x] : c[x];
        sg[x] = static_cast<std::uint8_t>(v > 0 ? v : 0);
      }
    }
    cv::morphologyEx(sig, tophat, cv::MORPH_TOPHAT,
      cv::getStructuringElement(cv::MORPH_RECT, cv::Size(params_.tophat_width_px, 1)));
  }
  std::uint8_t raw_buf[4096];
  std::uint8_t sig_buf[4096];
  std::vector<std::uint8_t> raw_vec, sig_vec;
  std::uint8_t * raw_store = raw_buf;
  std::uint8_t * sig_store = sig_buf;
  if (cols > 4096) {
    raw_vec.resize(static_cast<size_t>(cols));
    sig_vec.resize(static_cast<size_t>(cols));
    raw_store = raw_vec.data();
    sig_store = sig_vec.data();
  }
  for (int y = row_begin; y < row_end; ++y) {
    int begin = 0, end = cols;
    if (ranges != nullptr) {
      begin = std::max(0, (*ranges)[static_cast<size_t>(y)].begin);
      end = std::min(cols, (*ranges)[static_cast<size_t>(y)].end);
    }
    const size_t iy = static_cast<size_t>(y);
    if (end <= begin) {
      RowResult rr;
      rr.column = std::numeric_limits<float>::quiet_NaN();
      rr.status = RowStatus::kOutsideRoi;
      store(iy, rr);
      continue;
    }
    if (!tophat.empty()) {
      store(iy, analyse_row(tophat.ptr<std::uint8_t>(y - row_begin), channel.ptr<std::uint8_t>(y - row_begin),
        0, cols, begin, end));
      continue;
    }
    const int lo = std::max(0, begin - margin);
    const int hi = std::min(cols, end + margin);
    const std::uint8_t * raw;
    if (frame.channels() == 1) {
      raw = frame.ptr<std::uint8_t>(y);
    } else {
      channel_row(frame, y, params_.channel, lo, hi, raw_store);
      raw = raw_store;
    }
    const std::uint8_t * sig = raw;
    if (!background_.empty()) {
      const std::uint8_t * bg = background_.ptr<std::uint8_t>(y);
      for (int x = lo; x < hi; ++x) {
        const int v = raw[x] - bg[x];
        sig_store[x] = static_cast<std::uint8_t>(v > 0 ? v : 0);
      }
      sig = sig_store;
    }
    store(iy, analyse_row(sig, raw, lo, hi, begin, end));
  }
}

StripeProfile StripeExtractor::extract(const cv::Mat & frame) const
{
  StripeProfile p;
  extract(frame, p);
  return p;
}

}  // namespace mantis_scanner
