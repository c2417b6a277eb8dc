#include <mantis_scanner/stripe.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <random>

using namespace mantis_scanner;

namespace
{

// Adds a Gaussian stripe (sigma px, amplitude) centred at `centre` to one row of a CV_8UC1 or
// CV_8UC3 (green) image holding float values in `acc`.
void add_gaussian(std::vector<double> & row, double centre, double sigma, double amplitude)
{
  for (size_t u = 0; u < row.size(); ++u) {
    const double x = static_cast<double>(u) - centre;
    row[u] += amplitude * std::exp(-x * x / (2 * sigma * sigma));
  }
}

cv::Mat to_image(const std::vector<std::vector<double>> & rows, bool color, double other_channels = 0.0)
{
  const int h = static_cast<int>(rows.size()), w = static_cast<int>(rows[0].size());
  cv::Mat img(h, w, color ? CV_8UC3 : CV_8UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto s = cv::saturate_cast<std::uint8_t>(rows[static_cast<size_t>(v)][static_cast<size_t>(u)]);
      if (color) {
        const auto o = cv::saturate_cast<std::uint8_t>(other_channels);
        img.at<cv::Vec3b>(v, u) = cv::Vec3b(o, s, o);
      } else {
        img.at<std::uint8_t>(v, u) = s;
      }
    }
  }
  return img;
}

struct StripeFrame
{
  cv::Mat image;
  std::vector<double> centres;
};

StripeFrame gaussian_frame(std::uint32_t seed, bool color, double sigma = 1.5, double noise = 2.0)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(40.0, 600.0);
  std::normal_distribution<double> n(0.0, noise);
  StripeFrame f;
  std::vector<std::vector<double>> rows(240, std::vector<double>(640, 30.0));
  for (auto & r : rows) {
    const double c = pos(rng);
    f.centres.push_back(c);
    add_gaussian(r, c, sigma, 150.0);
    for (auto & x : r) {
      x += n(rng);
    }
  }
  f.image = to_image(rows, color, 25.0);
  return f;
}

double rms_error(const StripeProfile & p, const std::vector<double> & centres, double & max_err, int & found)
{
  double ss = 0.0;
  max_err = 0.0;
  found = 0;
  for (size_t v = 0; v < centres.size(); ++v) {
    if (!p.found(static_cast<int>(v))) {
      continue;
    }
    ++found;
    const double e = p.column[v] - centres[v];
    ss += e * e;
    max_err = std::max(max_err, std::abs(e));
  }
  return std::sqrt(ss / std::max(found, 1));
}

}  // namespace

TEST(Stripe, CentroidSubpixelErrorBelowTenthPixel)
{
  const StripeFrame f = gaussian_frame(11, true);
  StripeExtractor ex;  // green channel, centroid
  const StripeProfile p = ex.extract(f.image);
  double max_err = 0;
  int found = 0;
  const double rms = rms_error(p, f.centres, max_err, found);
  EXPECT_EQ(found, 240);
  EXPECT_LT(rms, 0.1);
  EXPECT_LT(max_err, 0.25);
}

TEST(Stripe, GaussianFitSubpixelErrorBelowTenthPixel)
{
  const StripeFrame f = gaussian_frame(12, false);
  StripeParams sp;
  sp.method = SubpixelMethod::kGaussian;
  StripeExtractor ex(sp);
  const StripeProfile p = ex.extract(f.image);
  double max_err = 0;
  int found = 0;
  const double rms = rms_error(p, f.centres, max_err, found);
  EXPECT_EQ(found, 240);
  EXPECT_LT(rms, 0.1);
  EXPECT_LT(max_err, 0.3);
}

TEST(Stripe, WidthIsTheFullWidthAtHalfMaximum)
{
  const StripeFrame f = gaussian_frame(13, false, 2.0, 0.0);
  const StripeProfile p = StripeExtractor().extract(f.image);
  for (int v = 0; v < p.rows(); ++v) {
    ASSERT_TRUE(p.found(v));
    EXPECT_NEAR(p.width[static_cast<size_t>(v)], 2.3548 * 2.0, 0.25) << "row " << v;
    EXPECT_NEAR(p.contrast[static_cast<size_t>(v)], 148.0, 3.5) << "row " << v;
  }
}

TEST(Stripe, CompetingDoublePeaksAreRejected)
{
  std::vector<std::vector<double>> rows(3, std::vector<double>(640, 20.0));
  add_gaussian(rows[0], 200.3, 1.5, 150.0);
  add_gaussian(rows[0], 420.0, 1.5, 140.0);   // a comparable second peak: ambiguous
  add_gaussian(rows[1], 200.3, 1.5, 150.0);
  add_gaussian(rows[1], 420.0, 1.5, 40.0);    // a weak reflection: the main peak wins
  add_gaussian(rows[2], 300.0, 1.5, 150.0);
  add_gaussian(rows[2], 305.0, 1.5, 150.0);   // two peaks closer than the exclusion: merged blob
  const StripeProfile p = StripeExtractor().extract(to_image(rows, false));
  EXPECT_EQ(p.status[0], RowStatus::kCompeting);
  EXPECT_TRUE(std::isnan(p.column[0]));
  ASSERT_EQ(p.status[1], RowStatus::kFound);
  EXPECT_NEAR(p.column[1], 200.3, 0.1);
  EXPECT_NE(p.status[2], RowStatus::kCompeting);
}

TEST(Stripe, BloomingAndWeakAndWideRowsAreRejected)
{
  std::vector<std::vector<double>> rows(3, std::vector<double>(640, 20.0));
  for (int u = 300; u < 330; ++u) {
    rows[0][static_cast<size_t>(u)] = 255.0;   // 30 px saturated blob
  }
  add_gaussian(rows[1], 100.0, 1.5, 12.0);    // below min_contrast 20
  for (int u = 387; u < 413; ++u) {
    rows[2][static_cast<size_t>(u)] += 150.0;  // a 26 px flat-topped stripe (grazing): > max 20
  }
  const StripeProfile p = StripeExtractor().extract(to_image(rows, false));
  EXPECT_EQ(p.status[0], RowStatus::kBlooming);
  EXPECT_EQ(p.status[1], RowStatus::kNoPeak);
  EXPECT_EQ(p.status[2], RowStatus::kTooWide);
  EXPECT_EQ(p.found_count(), 0);
}

TEST(Stripe, AmbientFrameRemovesStaticBrightStructure)
{
  std::vector<std::vector<double>> amb(8, std::vector<double>(640, 20.0));
  for (auto & r : amb) {
    add_gaussian(r, 500.0, 3.0, 200.0);  // a lamp brighter than the laser
  }
  auto lit = amb;
  for (auto & r : lit) {
    add_gaussian(r, 150.4, 1.5, 120.0);
  }
  StripeExtractor ex;
  const cv::Mat frame = to_image(lit, false);
  const StripeProfile without = ex.extract(frame);
  EXPECT_EQ(without.found_count(), 0);  // the lamp competes (or wins)
  ex.set_ambient(to_image(amb, false));
  const StripeProfile with = ex.extract(frame);
  ASSERT_EQ(with.found_count(), 8);
  for (int v = 0; v < 8; ++v) {
    EXPECT_NEAR(with.column[static_cast<size_t>(v)], 150.4, 0.1);
  }
}

TEST(Stripe, RunningBackgroundLearnsStaticStructure)
{
  StripeExtractor ex;
  std::vector<std::vector<double>> base(8, std::vector<double>(640, 20.0));
  for (auto & r : base) {
    add_gaussian(r, 500.0, 3.0, 200.0);
  }
  // Frames with the laser at different columns teach the background; then a new one is found.
  for (int k = 0; k < 6; ++k) {
    auto rows = base;
    for (auto & r : rows) {
      add_gaussian(r, 100.0 + 40.0 * k, 1.5, 120.0);
    }
    const cv::Mat f = to_image(rows, false);
    StripeProfile p = ex.extract(f);
    ex.update_running_background(f, p, 0.5f);
  }
  auto rows = base;
  for (auto & r : rows) {
    add_gaussian(r, 380.6, 1.5, 120.0);
  }
  const StripeProfile p = ex.extract(to_image(rows, false));
  ASSERT_EQ(p.found_count(), 8);
  EXPECT_NEAR(p.column[0], 380.6, 0.15);
}

TEST(Stripe, GreenExcessChannelIgnoresWhiteStructure)
{
  // White bar (all channels bright) and a green laser: the green channel alone sees a competing
  // peak, G - (R + B) / 2 sees only the laser.
  cv::Mat img(4, 640, CV_8UC3, cv::Scalar(30, 30, 30));
  for (int v = 0; v < 4; ++v) {
    for (int u = 0; u < 640; ++u) {
      const double white = 200.0 * std::exp(-std::pow(u - 450.0, 2) / (2 * 9.0));
      const double laser = 150.0 * std::exp(-std::pow(u - 120.7, 2) / (2 * 2.25));
      img.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(30 + white + 0.1 * laser),
        cv::saturate_cast<std::uint8_t>(30 + white + laser), cv::saturate_cast<std::uint8_t>(30 + white + 0.1 * laser));
    }
  }
  StripeParams g;
  g.channel = LaserChannel::kGreen;
  EXPECT_EQ(StripeExtractor(g).extract(img).found_count(), 0);
  StripeParams ge;
  ge.channel = LaserChannel::kGreenExcess;
  const StripeProfile p = StripeExtractor(ge).extract(img);
  ASSERT_EQ(p.found_count(), 4);
  EXPECT_NEAR(p.column[0], 120.7, 0.1);
}

TEST(Stripe, ColumnRangesRestrictTheSearchAndThreadsDoNotChangeTheResult)
{
  const StripeFrame f = gaussian_frame(14, true);
  StripeExtractor ex;
  StripeProfile one, two;
  ex.extract(f.image, one, nullptr, 1);
  ex.extract(f.image, two, nullptr, 2);
  for (int v = 0; v < one.rows(); ++v) {
    ASSERT_EQ(one.status[static_cast<size_t>(v)], two.status[static_cast<size_t>(v)]);
    ASSERT_EQ(one.column[static_cast<size_t>(v)], two.column[static_cast<size_t>(v)]);
  }
  std::vector<ColumnRange> ranges(240);
  for (int v = 0; v < 240; ++v) {
    const int c = static_cast<int>(f.centres[static_cast<size_t>(v)]);
    ranges[static_cast<size_t>(v)] = v % 2 ? ColumnRange{c - 10, c + 10} : ColumnRange{c + 20, c + 60};
  }
  StripeProfile roi;
  ex.extract(f.image, roi, &ranges);
  for (int v = 0; v < 240; ++v) {
    if (v % 2) {
      ASSERT_TRUE(roi.found(v));
      EXPECT_EQ(roi.column[static_cast<size_t>(v)], one.column[static_cast<size_t>(v)]);
    } else {
      EXPECT_FALSE(roi.found(v)) << "row " << v;
    }
  }
}

// A narrow green stripe (sigma 0.75 px, as the simulator draws it on a board at 1.2 m) on a
// bright white surface: it clips at 255 in green over 2-3 px, and both estimators lock onto
// pixel centres. The red and blue pixels see the laser attenuated (0.25, 0.15) and do not clip;
// the saturation fallback takes the centre from them.
namespace
{

struct PhaseStats
{
  double rms = 0.0;
  double worst_bias = 0.0;   // largest |mean error| over ten sub-pixel phase bins
  int found = 0;
};

PhaseStats phase_stats(const StripeProfile & p, const std::vector<double> & centres)
{
  PhaseStats st;
  double sum[10] = {}, ss = 0.0;
  int n[10] = {};
  for (size_t v = 0; v < centres.size(); ++v) {
    if (!p.found(static_cast<int>(v))) {
      continue;
    }
    const double e = p.column[v] - centres[v];
    const int b = std::min(9, static_cast<int>((centres[v] - std::floor(centres[v])) * 10.0));
    sum[b] += e;
    ++n[b];
    ss += e * e;
    ++st.found;
  }
  st.rms = std::sqrt(ss / std::max(st.found, 1));
  for (int b = 0; b < 10; ++b) {
    if (n[b] > 0) {
      st.worst_bias = std::max(st.worst_bias, std::abs(sum[b] / n[b]));
    }
  }
  return st;
}

}  // namespace

TEST(Stripe, SaturatedStripeCentreComesFromAnUnsaturatedColourChannel)
{
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> pos(40.0, 600.0);
  std::normal_distribution<double> noise(0.0, 1.5);
  const int h = 400, w = 640;
  const double white = 220.0, gain[3] = {0.15, 1.0, 0.25};   // B, G, R response to 532 nm
  cv::Mat ambient(h, w, CV_8UC3, cv::Scalar::all(white));
  cv::Mat frame(h, w, CV_8UC3);
  std::vector<double> centres;
  for (int v = 0; v < h; ++v) {
    const double c = pos(rng);
    centres.push_back(c);
    for (int u = 0; u < w; ++u) {
      const double x = u - c;
      const double laser = 140.0 * std::exp(-x * x / (2 * 0.75 * 0.75));
      for (int k = 0; k < 3; ++k) {
        frame.at<cv::Vec3b>(v, u)[k] = cv::saturate_cast<std::uint8_t>(white + gain[k] * laser + noise(rng));
      }
    }
  }
  StripeParams off;
  off.saturation_fallback = false;
  StripeExtractor plain(off);
  plain.set_ambient(ambient);
  const PhaseStats locked = phase_stats(plain.extract(frame), centres);
  EXPECT_EQ(locked.found, h);
  EXPECT_GT(locked.worst_bias, 0.1);   // the clipped green profile is pulled to pixel centres

  StripeExtractor fallback;   // default: saturation_fallback on
  // Without an ambient frame it stays off (the other channels also hold the scene).
  const StripeProfile without = fallback.extract(frame);
  const StripeProfile without_off = StripeExtractor(off).extract(frame);
  EXPECT_EQ(without.found_count(), h);
  EXPECT_EQ(without.column, without_off.column);
  fallback.set_ambient(ambient);
  const StripeProfile p = fallback.extract(frame);
  const PhaseStats fixed = phase_stats(p, centres);
  EXPECT_EQ(fixed.found, h);
  std::printf("clipped green: rms %.3f px, worst phase bias %.3f px; fallback: rms %.3f px, worst "
    "phase bias %.3f px\n", locked.rms, locked.worst_bias, fixed.rms, fixed.worst_bias);
  EXPECT_LT(fixed.worst_bias, 0.045);
  EXPECT_LT(fixed.rms, 0.08);
  EXPECT_LT(fixed.rms, 0.6 * locked.rms);
  // Contrast and width are still those of the (clipped) green channel.
  const StripeProfile q = plain.extract(frame);
  EXPECT_FLOAT_EQ(p.contrast[7], q.contrast[7]);
  EXPECT_FLOAT_EQ(p.width[7], q.width[7]);
}

TEST(Stripe, InvalidParamsAndFramesThrow)
{
  StripeParams p;
  p.min_contrast = -1;
  EXPECT_THROW(StripeExtractor{p}, std::invalid_argument);
  p = StripeParams{};
  p.competing_peak_ratio = 0.0;
  EXPECT_THROW(StripeExtractor{p}, std::invalid_argument);
  p = StripeParams{};
  p.fallback_min_contrast = 0.0;
  EXPECT_THROW(StripeExtractor{p}, std::invalid_argument);
  StripeExtractor ex;
  EXPECT_THROW(ex.extract(cv::Mat(10, 10, CV_32FC1)), std::invalid_argument);
  EXPECT_THROW(ex.extract(cv::Mat()), std::invalid_argument);
}
