#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include <opencv2/imgproc.hpp>

#include "mantis_detection/cascade.hpp"
#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/synthetic.hpp"

using namespace mantis::detection;

TEST(Cascade, IntegralSumsMatchDirectSums)
{
  cv::Mat img(30, 40, CV_32F);
  cv::RNG rng(3);
  rng.fill(img, cv::RNG::UNIFORM, 0.0, 1.0);
  const IntegralImages ii(img);
  EXPECT_NEAR(ii.rect_sum(3, 4, 10, 7), cv::sum(img(cv::Rect(3, 4, 10, 7)))[0], 1e-5);
  const cv::Mat ones(30, 40, CV_32F, cv::Scalar(1.0f));
  const IntegralImages io(ones);
  // A tilted rectangle with sides w and h (in diagonal steps) covers 2 w h pixels.
  EXPECT_NEAR(io.tilted_sum(10, 2, 5, 3), 2.0 * 5 * 3, 1e-9);
  EXPECT_NEAR(io.tilted_sum(20, 0, 7, 9), 2.0 * 7 * 9, 1e-9);
  // Additivity along the w direction on random data.
  EXPECT_NEAR(ii.tilted_sum(12, 1, 6, 4), ii.tilted_sum(12, 1, 2, 4) + ii.tilted_sum(14, 3, 4, 4), 1e-9);
  EXPECT_THROW(ii.tilted_sum(1, 0, 3, 4), std::invalid_argument);
}

TEST(Cascade, FeaturesFitTheWindowAndAreDeterministic)
{
  const cv::Size win(20, 20);
  const auto a = generate_haar_features(win, 500, 7);
  const auto b = generate_haar_features(win, 500, 7);
  ASSERT_EQ(a.size(), 500u);
  cv::Mat img(20, 20, CV_32F);
  cv::RNG rng(1);
  rng.fill(img, cv::RNG::UNIFORM, 0.0, 1.0);
  const IntegralImages ii(img);
  int tilted = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    // Evaluating every feature must stay inside the window (tilted_sum throws otherwise).
    EXPECT_NO_THROW(a[i].evaluate(ii, {0, 0}, win, 0.01));
    EXPECT_EQ(a[i].evaluate(ii, {0, 0}, win, 0.01), b[i].evaluate(ii, {0, 0}, win, 0.01));
    tilted += a[i].tilted ? 1 : 0;
  }
  EXPECT_GT(tilted, 50);
  // Features are invariant to a constant offset of the window.
  const IntegralImages shifted(img + 5.0f);
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_NEAR(a[i].evaluate(ii, {0, 0}, win, 0.01), a[i].evaluate(shifted, {0, 0}, win, 0.01), 1e-3);
  }
}

namespace
{
struct WindowSet
{
  std::vector<cv::Mat> depth_pos, int_pos, depth_neg, int_neg;
  std::vector<int> neg_is_picture;
};

cv::Mat crop(const cv::Mat & img, const Box & b, cv::Size win)
{
  cv::Mat f;
  img.convertTo(f, CV_32F);
  cv::Mat out;
  const cv::Rect r(static_cast<int>(b.x), static_cast<int>(b.y), static_cast<int>(b.w), static_cast<int>(b.h));
  cv::resize(f(r & cv::Rect(0, 0, img.cols, img.rows)), out, win, 0, 0, cv::INTER_AREA);
  return out;
}

WindowSet make_windows(std::uint64_t first_seed, int scenes, std::uint64_t seed)
{
  const cv::Size win(20, 20);
  std::mt19937_64 rng(seed);
  auto uni = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  WindowSet w;
  for (int i = 0; i < scenes; ++i) {
    SyntheticSceneParams p;
    p.seed = first_seed + static_cast<std::uint64_t>(i);
    p.num_cans = 1;
    const auto s = render_mug_scene(p);
    cv::Mat intensity;
    s.image.convertTo(intensity, CV_32F, 1.0 / 255.0);
    for (const auto & m : s.mugs) {
      for (int j = 0; j < 6; ++j) {
        const Box b = j == 0 ? m : Box{m.x + uni(-1.5, 1.5), m.y + uni(-1.5, 1.5), m.w, m.h};
        w.depth_pos.push_back(crop(s.depth, b, win));
        w.int_pos.push_back(crop(intensity, b, win));
      }
    }
    std::vector<Box> negs(s.pictures.begin(), s.pictures.end());
    negs.insert(negs.end(), s.cans.begin(), s.cans.end());
    const std::size_t n_named = negs.size();
    while (negs.size() < n_named + 40) {
      const double side = uni(24, 34);
      const Box b{uni(0, s.image.cols - side), uni(0, s.image.rows - side), side, side};
      double best = 0.0;
      for (const auto & m : s.mugs) {
        best = std::max(best, iou(b, m));
      }
      if (best < 0.3) {
        negs.push_back(b);
      }
    }
    for (std::size_t k = 0; k < negs.size(); ++k) {
      w.depth_neg.push_back(crop(s.depth, negs[k], win));
      w.int_neg.push_back(crop(intensity, negs[k], win));
      w.neg_is_picture.push_back(k < s.pictures.size() ? 1 : 0);
    }
  }
  return w;
}
}  // namespace

TEST(Cascade, StagesMeetTargetsAndCombinedCascadeRejectsNegatives)
{
  const auto features = generate_haar_features({20, 20}, 300, 11);
  const auto train = make_windows(2000, 80, 1);
  const auto test = make_windows(8000, 15, 2);
  constexpr double kDepthStd = 0.005;  // metres
  constexpr double kIntensityStd = 0.02;
  CascadeParams cp;
  cp.max_stages = 5;
  cp.stage_hit_rate = 0.995;
  Cascade depth;
  depth.train(haar_feature_matrix(train.depth_pos, features, kDepthStd),
    haar_feature_matrix(train.depth_neg, features, kDepthStd), cp);
  Cascade intensity;
  intensity.train(haar_feature_matrix(train.int_pos, features, kIntensityStd),
    haar_feature_matrix(train.int_neg, features, kIntensityStd), cp);
  for (const auto * c : {&depth, &intensity}) {
    ASSERT_GE(c->num_stages(), 1);
    for (const auto & st : c->stages()) {
      EXPECT_GE(st.hit_rate, cp.stage_hit_rate);
      EXPECT_LE(st.false_alarm, cp.stage_false_alarm);
    }
  }
  const auto dp = haar_feature_matrix(test.depth_pos, features, kDepthStd);
  const auto ip = haar_feature_matrix(test.int_pos, features, kIntensityStd);
  const auto dn = haar_feature_matrix(test.depth_neg, features, kDepthStd);
  const auto in = haar_feature_matrix(test.int_neg, features, kIntensityStd);
  const std::vector<const Cascade *> both = {&depth, &intensity};
  int hits = 0;
  int depth_hits = 0;
  int intensity_hits = 0;
  for (int i = 0; i < dp.rows; ++i) {
    depth_hits += depth.accept(dp.row(i)) ? 1 : 0;
    intensity_hits += intensity.accept(ip.row(i)) ? 1 : 0;
    const auto r = combine_serial(both, {dp.row(i), ip.row(i)});
    EXPECT_EQ(r.accepted, combine_interleaved(both, {dp.row(i), ip.row(i)}).accepted);
    hits += r.accepted ? 1 : 0;
  }
  int false_alarms = 0;
  int pictures = 0;
  int pictures_intensity = 0;
  int pictures_combined = 0;
  long long serial_cost = 0;
  long long interleaved_cost = 0;
  for (int i = 0; i < dn.rows; ++i) {
    const auto r = combine_serial(both, {dn.row(i), in.row(i)});
    const auto q = combine_interleaved(both, {dn.row(i), in.row(i)});
    EXPECT_EQ(r.accepted, q.accepted);
    serial_cost += r.stages_evaluated;
    interleaved_cost += q.stages_evaluated;
    false_alarms += r.accepted ? 1 : 0;
    if (test.neg_is_picture[static_cast<std::size_t>(i)]) {
      ++pictures;
      pictures_intensity += intensity.accept(in.row(i)) ? 1 : 0;
      pictures_combined += r.accepted ? 1 : 0;
    }
  }
  const double hit_rate = static_cast<double>(hits) / dp.rows;
  const double fa_rate = static_cast<double>(false_alarms) / dn.rows;
  std::printf("held-out hit rates: depth %.3f, intensity %.3f\n", static_cast<double>(depth_hits) / dp.rows,
    static_cast<double>(intensity_hits) / dp.rows);
  std::printf("cascades: depth %d stages, intensity %d stages; held-out hit rate %.3f, false-alarm "
    "rate %.4f (%d of %d); pictures passed: intensity %d, combined %d of %d; stage evaluations per "
    "negative: serial %.2f, interleaved %.2f\n", depth.num_stages(), intensity.num_stages(), hit_rate,
    fa_rate, false_alarms, dn.rows, pictures_intensity, pictures_combined, pictures,
    static_cast<double>(serial_cost) / dn.rows, static_cast<double>(interleaved_cost) / dn.rows);
  EXPECT_GT(hit_rate, 0.85);
  EXPECT_LT(fa_rate, 0.05);
  EXPECT_LE(pictures_combined, pictures_intensity);
  EXPECT_LT(pictures_combined, pictures / 4 + 1);
}
