#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <opencv2/imgproc.hpp>

#include "mantis_detection/patch_dictionary.hpp"

using namespace mantis::detection;

namespace
{
cv::Mat random_image(int w, int h, std::uint64_t seed, float lo, float hi)
{
  cv::Mat m(h, w, CV_32F);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, lo, hi);
  // Smooth a little so that templates and windows have realistic structure.
  cv::GaussianBlur(m, m, cv::Size(3, 3), 0.8);
  return m;
}
}  // namespace

TEST(PatchDictionary, MedianFilterEqualsOpenCv)
{
  // median_filter_u8 replaces cv::medianBlur for the depth medians: the same values for every
  // side (borders replicated), on noisy and on smooth images, and images smaller than the window.
  cv::RNG rng(11);
  for (int t = 0; t < 24; ++t) {
    const int w = 1 + rng.uniform(0, 70);
    const int h = 1 + rng.uniform(0, 50);
    cv::Mat img(h, w, CV_8U);
    rng.fill(img, cv::RNG::UNIFORM, t % 3 == 0 ? 0 : 100, t % 3 == 0 ? 256 : 112);
    if (t % 3 == 2) {
      cv::GaussianBlur(img, img, cv::Size(0, 0), 2.0);
    }
    for (int side = 1; side <= 19; side += 2) {
      cv::Mat expected;
      cv::medianBlur(img, expected, side);
      const cv::Mat got = median_filter_u8(img, side);
      ASSERT_EQ(got.size(), img.size());
      EXPECT_EQ(cv::countNonZero(got != expected), 0) << "side " << side << ", image " << w << "x" << h;
    }
  }
  EXPECT_THROW(median_filter_u8(cv::Mat(4, 4, CV_8U), 4), std::invalid_argument);
  EXPECT_THROW(median_filter_u8(cv::Mat(4, 4, CV_32F), 3), std::invalid_argument);
}

TEST(PatchDictionary, IntensityNccMatchesReference)
{
  const cv::Mat img = random_image(64, 48, 7, 0.0f, 1.0f);
  const cv::Mat templ = random_image(64, 48, 8, 0.0f, 1.0f)(cv::Rect(10, 10, 9, 9)).clone();
  const cv::Mat map = ncc_map(img, templ, Channel::kIntensity);
  ASSERT_EQ(map.cols, 64 - 9 + 1);
  ASSERT_EQ(map.rows, 48 - 9 + 1);
  double max_err = 0.0;
  for (int y = 0; y < map.rows; y += 3) {
    for (int x = 0; x < map.cols; x += 3) {
      const double ref = ncc_reference(img, templ, {x, y}, Channel::kIntensity);
      max_err = std::max(max_err, std::abs(ref - map.at<float>(y, x)));
    }
  }
  EXPECT_LT(max_err, 1e-4);
  // A template cut from the image itself correlates perfectly at its own position.
  const cv::Mat self = img(cv::Rect(20, 15, 7, 7)).clone();
  EXPECT_NEAR(ncc_map(img, self, Channel::kGradient).at<float>(15, 20), 1.0f, 1e-4);
}

TEST(PatchDictionary, DepthNccMatchesMedianReference)
{
  cv::Mat depth = random_image(50, 40, 11, 1.0f, 1.3f);
  depth.at<float>(5, 5) = std::numeric_limits<float>::quiet_NaN();
  const cv::Mat templ = random_image(50, 40, 12, 1.0f, 1.3f)(cv::Rect(3, 3, 7, 7)).clone();
  const cv::Mat map = ncc_map(depth, templ, Channel::kDepth);
  double max_err = 0.0;
  for (int y = 0; y < map.rows; ++y) {
    for (int x = 0; x < map.cols; ++x) {
      const double ref = ncc_reference(depth, templ, {x, y}, Channel::kDepth);
      max_err = std::max(max_err, std::abs(ref - map.at<float>(y, x)));
    }
  }
  // The map's per-position image median is found on 256 quantised levels over the image range.
  EXPECT_LT(max_err, 0.01);
  // With the exact per-position median the map equals the reference.
  const cv::Mat exact = ncc_map(depth, templ, Channel::kDepth, 0.003, DepthMedian::kExact);
  double exact_err = 0.0;
  for (int y = 0; y < exact.rows; ++y) {
    for (int x = 0; x < exact.cols; ++x) {
      exact_err = std::max(exact_err,
        std::abs(ncc_reference(depth, templ, {x, y}, Channel::kDepth) - exact.at<float>(y, x)));
    }
  }
  EXPECT_LT(exact_err, 1e-4);
  std::printf("depth NCC max error vs reference: quantised median %.5f, exact median %.2e\n", max_err, exact_err);
}

TEST(PatchDictionary, DepthNccKeepsAbsoluteShape)
{
  // A 5 cm bump correlates with a 5 cm bump template and not with a flat wall.
  cv::Mat depth(40, 40, CV_32F, cv::Scalar(2.0f));
  cv::circle(depth, {20, 20}, 4, cv::Scalar(1.95), -1);
  const cv::Mat templ = depth(cv::Rect(15, 15, 11, 11)).clone();
  const cv::Mat map = ncc_map(depth, templ, Channel::kDepth);
  EXPECT_NEAR(map.at<float>(15, 15), 1.0f, 1e-3);
  EXPECT_FLOAT_EQ(map.at<float>(0, 0), 0.0f);  // flat window: no correlation
}

TEST(PatchDictionary, ResponseIsMaxOverNeighbourhood)
{
  const cv::Mat img = random_image(60, 60, 3, 0.0f, 1.0f);
  ChannelImages ch = compute_channels(img, cv::Mat());
  PatchDictionary dict;
  dict.window = {24, 24};
  dict.entries.push_back(PatchEntry{Channel::kIntensity, ch.intensity(cv::Rect(30, 30, 7, 7)).clone(),
    cv::Point(4, 4)});
  const auto maps = response_maps(ch, dict);
  float f = 0.0f;
  // Window top-left (24, 24) puts the patch at (28, 28); the true position (30, 30) lies within
  // the 7x7 neighbourhood, so the response is the perfect match.
  sample_features(maps, dict, {24, 24}, &f);
  EXPECT_NEAR(f, 1.0f, 1e-4);
  const cv::Mat raw = ncc_map(ch.intensity, dict.entries[0].patch, Channel::kIntensity);
  sample_features(maps, dict, {10, 5}, &f);
  double mx = -1.0;
  cv::minMaxLoc(raw(cv::Rect(14 - 3, 9 - 3, 7, 7)), nullptr, &mx);
  EXPECT_FLOAT_EQ(f, static_cast<float>(mx));
}

TEST(PatchDictionary, BuildIsDeterministicAndRespectsParams)
{
  std::vector<ChannelImages> windows;
  for (int i = 0; i < 5; ++i) {
    windows.push_back(compute_channels(random_image(24, 24, 100 + i, 0.0f, 1.0f),
      random_image(24, 24, 200 + i, 1.0f, 1.2f)));
  }
  DictionaryParams p;
  p.num_patches = 30;
  p.channels = {Channel::kIntensity, Channel::kGradient, Channel::kDepth};
  p.seed = 5;
  const auto a = build_dictionary(windows, {24, 24}, p);
  const auto b = build_dictionary(windows, {24, 24}, p);
  ASSERT_EQ(a.entries.size(), 30u);
  int depth_entries = 0;
  for (std::size_t i = 0; i < a.entries.size(); ++i) {
    const auto & e = a.entries[i];
    EXPECT_EQ(e.offset, b.entries[i].offset);
    EXPECT_EQ(cv::norm(e.patch, b.entries[i].patch, cv::NORM_INF), 0.0);
    EXPECT_GE(e.patch.cols, p.min_patch_size);
    EXPECT_LE(e.patch.cols, p.max_patch_size);
    EXPECT_LE(e.offset.x + e.patch.cols, 24);
    EXPECT_LE(e.offset.y + e.patch.rows, 24);
    depth_entries += e.channel == Channel::kDepth ? 1 : 0;
  }
  EXPECT_GT(depth_entries, 0);
  p.num_patches = 0;
  EXPECT_THROW(build_dictionary(windows, {24, 24}, p), std::invalid_argument);
}

TEST(PatchDictionary, WindowFeaturesEqualWholeImageMapsForAnyRegion)
{
  // A dictionary on all three channels, depth with holes; the region-restricted, banded path the
  // detector uses must give exactly the whole-image maps' responses (same arithmetic).
  const cv::Mat img = random_image(90, 70, 11, 0.0f, 1.0f);
  cv::Mat depth = random_image(90, 70, 12, 1.0f, 1.3f);
  depth(cv::Rect(40, 20, 6, 5)).setTo(std::numeric_limits<float>::quiet_NaN());
  const ChannelImages ch = compute_channels(img, depth);
  std::vector<ChannelImages> windows;
  for (int i = 0; i < 4; ++i) {
    windows.push_back(compute_channels(random_image(24, 24, 300 + i, 0.0f, 1.0f),
      random_image(24, 24, 400 + i, 1.0f, 1.3f)));
  }
  DictionaryParams p;
  p.num_patches = 25;
  p.channels = {Channel::kIntensity, Channel::kGradient, Channel::kDepth};
  p.seed = 9;
  const PatchDictionary dict = build_dictionary(windows, {24, 24}, p);
  const auto maps = response_maps(ch, dict);
  // Windows in two separate clusters (the region is their bounding box) and a single far one.
  std::vector<cv::Point> pts;
  for (int y = 2; y < 12; y += 2) {
    for (int x = 0; x < 10; x += 2) {
      pts.emplace_back(x, y);
    }
  }
  pts.emplace_back(60, 40);
  pts.emplace_back(66, 46);
  const std::vector<float> cols = window_features(ch, dict, pts);
  ASSERT_EQ(cols.size(), pts.size() * dict.entries.size());
  const ResponseEngine engine(ch, dict);
  const std::vector<cv::Point> tail(pts.end() - 2, pts.end());
  const std::vector<float> tail_cols = engine.window_features(tail);
  std::vector<float> f(dict.entries.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    sample_features(maps, dict, pts[i], f.data());
    for (std::size_t k = 0; k < dict.entries.size(); ++k) {
      ASSERT_EQ(cols[k * pts.size() + i], f[k]) << "window " << i << " entry " << k;
      if (i + 2 >= pts.size()) {
        ASSERT_EQ(tail_cols[k * 2 + (i + 2 - pts.size())], f[k]) << "engine, window " << i << " entry " << k;
      }
    }
  }
  EXPECT_TRUE(window_features(ch, dict, {}).empty());
  // Engines of two dictionaries on one ChannelCache (the second reuses the first's integral
  // images and depth medians and adds what it lacks) give what engines of their own give.
  const PatchDictionary part = select_entries(dict, {3, 1, 4});
  ChannelCache cache(ch);
  const ResponseEngine first(cache, part);
  const ResponseEngine second(cache, dict);
  EXPECT_EQ(first.window_features(pts), window_features(ch, part, pts));
  EXPECT_EQ(second.window_features(pts), cols);
}

TEST(PatchDictionary, NoReturnChannelIsTheScannerDepthsMissingReturns)
{
  // The mask: 1 where the scanner depth is NaN or <= 0 (no laser return), 0 where it has a depth.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const cv::Mat scanner = (cv::Mat_<float>(1, 5) << 1.2f, nan, 0.0f, -0.5f, 0.4f);
  const cv::Mat mask = no_return_mask(scanner);
  ASSERT_EQ(mask.type(), CV_32FC1);
  EXPECT_EQ(cv::countNonZero(mask != (cv::Mat_<float>(1, 5) << 0.0f, 1.0f, 1.0f, 1.0f, 0.0f)), 0);
  EXPECT_THROW(no_return_mask(cv::Mat(2, 2, CV_16U, cv::Scalar(0))), std::invalid_argument);

  // A dark object's silhouette: the channel holds it, and a mask of the wrong size is refused.
  const cv::Mat img = random_image(80, 60, 21, 0.0f, 1.0f);
  const cv::Mat depth = random_image(80, 60, 22, 1.0f, 1.3f);
  cv::Mat silhouette(60, 80, CV_32F, cv::Scalar(0.0f));
  cv::circle(silhouette, {40, 30}, 12, cv::Scalar(1.0f), cv::FILLED);
  const ChannelImages ch = compute_channels(img, depth, silhouette);
  EXPECT_EQ(cv::countNonZero(ch.no_return != silhouette), 0);
  EXPECT_THROW(compute_channels(img, depth, cv::Mat(10, 10, CV_32F, cv::Scalar(0.0f))), std::invalid_argument);

  // Its NCC is the mean-normalised one (as for intensity).
  const cv::Mat templ = silhouette(cv::Rect(25, 20, 9, 9)).clone();
  const cv::Mat map = ncc_map(silhouette, templ, Channel::kNoReturn);
  EXPECT_EQ(cv::countNonZero(map != ncc_map(silhouette, templ, Channel::kIntensity)), 0);
  EXPECT_NEAR(map.at<float>(20, 25), 1.0f, 1e-4);
  EXPECT_NEAR(ncc_reference(silhouette, templ, {31, 18}, Channel::kNoReturn), map.at<float>(18, 31), 1e-4);

  // Dictionaries draw no-return patches only where the mask has structure (an edge of the
  // silhouette); an all-dark window gives none.
  std::vector<ChannelImages> windows{compute_channels(img(cv::Rect(28, 18, 24, 24)), depth(cv::Rect(28, 18, 24, 24)),
      silhouette(cv::Rect(28, 18, 24, 24)))};
  DictionaryParams p;
  p.num_patches = 40;
  p.channels = {Channel::kIntensity, Channel::kGradient, Channel::kDepth, Channel::kNoReturn};
  const PatchDictionary dict = build_dictionary(windows, {24, 24}, p);
  int no_return = 0;
  for (const auto & e : dict.entries) {
    if (e.channel == Channel::kNoReturn) {
      ++no_return;
      cv::Scalar mean;
      cv::Scalar sd;
      cv::meanStdDev(e.patch, mean, sd);
      EXPECT_GE(sd[0], p.min_patch_std_intensity);
    }
  }
  EXPECT_GT(no_return, 0);
  p.channels = {Channel::kNoReturn};
  const cv::Mat dark(24, 24, CV_32F, cv::Scalar(1.0f));
  EXPECT_THROW(build_dictionary({compute_channels(img(cv::Rect(0, 0, 24, 24)), cv::Mat(), dark)}, {24, 24}, p),
    std::invalid_argument);

  // A dictionary with no-return entries on images without the mask is refused, naming the channel.
  try {
    response_maps(compute_channels(img, depth), dict);
    ADD_FAILURE() << "the images lack the no-return channel";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("no-return"), std::string::npos) << e.what();
  }
  EXPECT_EQ(response_maps(ch, dict).size(), dict.entries.size());
}
