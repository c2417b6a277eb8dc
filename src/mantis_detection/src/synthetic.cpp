#include "mantis_detection/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace mantis::detection
{

void validate(const SyntheticSceneParams & params)
{
  if (params.size.width < 32 || params.size.height < 32) {
    throw std::invalid_argument("SyntheticSceneParams.size must be at least 32x32");
  }
  if (!(params.fx > 0.0) || !(params.min_depth > 0.0) || params.max_depth < params.min_depth ||
    params.wall_depth <= params.max_depth)
  {
    throw std::invalid_argument(
      "SyntheticSceneParams: need fx > 0 and 0 < min_depth <= max_depth < wall_depth");
  }
  if (params.num_mugs < 0 || params.num_pictures < 0 || params.num_cans < 0 || params.clutter < 0) {
    throw std::invalid_argument("SyntheticSceneParams: counts must be >= 0");
  }
}

namespace
{

/// Draws the mug's 2-D appearance into `image` at `box`; returns the body and handle masks.
void draw_mug_appearance(cv::Mat & image, cv::Mat & body_mask, cv::Mat & handle_mask,
  const cv::Rect & box, double brightness)
{
  const int body_w = static_cast<int>(std::lround(box.width * 0.73));
  const cv::Rect body(box.x, box.y, body_w, box.height);
  body_mask(body).setTo(255);
  const cv::Point centre(box.x + body_w, box.y + box.height / 2);
  const cv::Size axes(std::max(2, box.width - body_w - 1), std::max(3, box.height / 3));
  const int thick = std::max(2, box.width / 12);
  cv::ellipse(handle_mask, centre, axes, 0.0, -90.0, 90.0, cv::Scalar(255), thick);
  handle_mask.setTo(0, body_mask);
  for (int y = body.y; y < body.y + body.height; ++y) {
    for (int x = body.x; x < body.x + body.width; ++x) {
      if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) {
        continue;
      }
      const double u = (x - body.x + 0.5) / body.width * 2.0 - 1.0;  // -1..1 across the body
      const double shade = 0.55 + 0.45 * std::sqrt(std::max(0.0, 1.0 - u * u));
      image.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(brightness * shade);
    }
  }
  image.setTo(cv::Scalar(brightness * 0.8), handle_mask);
}

}  // namespace

SyntheticScene render_mug_scene(const SyntheticSceneParams & params)
{
  validate(params);
  std::mt19937_64 rng(params.seed);
  auto uni = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const int w = params.size.width;
  const int h = params.size.height;
  SyntheticScene s;
  s.fx = params.fx;
  s.fy = params.fx;

  // Background texture: blurred noise plus clutter rectangles.
  cv::Mat noise(h, w, CV_32F);
  cv::RNG cvrng(params.seed * 7919u + 1u);
  cvrng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::normalize(noise, noise, 60.0, 140.0, cv::NORM_MINMAX);
  noise.convertTo(s.image, CV_8U);
  for (int i = 0; i < params.clutter; ++i) {
    const int cw = static_cast<int>(uni(6, w / 4.0));
    const int ch = static_cast<int>(uni(6, h / 4.0));
    const cv::Rect r(static_cast<int>(uni(0, w - cw)), static_cast<int>(uni(0, h - ch)), cw, ch);
    cv::rectangle(s.image, r, cv::Scalar(uni(30, 220)), -1);
  }
  // Wall plane, slightly slanted.
  s.depth.create(h, w, CV_32F);
  const double slant = uni(-0.2, 0.2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      s.depth.at<float>(y, x) =
        static_cast<float>(params.wall_depth + slant * (x - w / 2.0) / w);
    }
  }

  std::vector<cv::Rect> placed;
  auto place = [&](double depth, cv::Rect & out) {
    const int bw = static_cast<int>(std::lround(params.mug_width * params.fx / depth));
    const int bh = static_cast<int>(std::lround(params.mug_height * params.fx / depth));
    for (int tries = 0; tries < 200; ++tries) {
      const cv::Rect r(static_cast<int>(uni(2, w - bw - 2)), static_cast<int>(uni(2, h - bh - 2)),
        bw, bh);
      // Keep a margin so that no two objects overlap (including a picture's board).
      const cv::Rect grown(r.x - bw / 3, r.y - bh / 3, r.width + 2 * (bw / 3), r.height + 2 * (bh / 3));
      bool free = true;
      for (const auto & p : placed) {
        if ((grown & p).area() > 0) {
          free = false;
          break;
        }
      }
      if (free) {
        out = r;
        placed.push_back(grown);
        return true;
      }
    }
    return false;
  };

  const int total = params.num_mugs + params.num_pictures;
  for (int k = 0; k < total + params.num_cans; ++k) {
    if (k >= total) {
      const double depth = uni(params.min_depth, params.max_depth);
      cv::Rect box;
      if (!place(depth, box)) {
        continue;
      }
      const double base = uni(30, 90);
      const double radius = params.mug_width / 2.0;
      for (int y = box.y; y < box.y + box.height; ++y) {
        for (int x = box.x; x < box.x + box.width; ++x) {
          const double u = (x - box.x + 0.5) / box.width * 2.0 - 1.0;
          const double stripe = ((y - box.y) / 3) % 2 ? 25.0 : 0.0;
          s.image.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(base + stripe);
          s.depth.at<float>(y, x) =
            static_cast<float>(depth + radius - radius * std::sqrt(std::max(0.0, 1.0 - u * u)));
        }
      }
      s.cans.push_back(Box{static_cast<double>(box.x), static_cast<double>(box.y),
        static_cast<double>(box.width), static_cast<double>(box.height)});
      continue;
    }
    const bool is_mug = k < params.num_mugs;
    const bool on_wall = !is_mug && uni(0.0, 1.0) < 0.5;
    const double depth = uni(params.min_depth, params.max_depth);
    cv::Rect box;
    if (!place(depth, box)) {
      continue;
    }
    cv::Mat body_mask = cv::Mat::zeros(h, w, CV_8U);
    cv::Mat handle_mask = cv::Mat::zeros(h, w, CV_8U);
    draw_mug_appearance(s.image, body_mask, handle_mask, box, uni(190, 250));
    const Box b{static_cast<double>(box.x), static_cast<double>(box.y),
      static_cast<double>(box.width), static_cast<double>(box.height)};
    if (is_mug) {
      s.mugs.push_back(b);
      const double radius = 0.73 * params.mug_width / 2.0;
      const int body_w = static_cast<int>(std::lround(box.width * 0.73));
      for (int y = box.y; y < box.y + box.height; ++y) {
        for (int x = box.x; x < box.x + box.width; ++x) {
          if (body_mask.at<std::uint8_t>(y, x)) {
            const double u = (x - box.x + 0.5) / body_w * 2.0 - 1.0;
            s.depth.at<float>(y, x) =
              static_cast<float>(depth + radius - radius * std::sqrt(std::max(0.0, 1.0 - u * u)));
          } else if (handle_mask.at<std::uint8_t>(y, x)) {
            s.depth.at<float>(y, x) = static_cast<float>(depth + radius);
          }
        }
      }
    } else {
      s.pictures.push_back(b);
      if (!on_wall) {
        // A flat board at the object's distance carrying the print.
        const cv::Rect board = cv::Rect(box.x - box.width / 3, box.y - box.height / 3,
            box.width + 2 * (box.width / 3), box.height + 2 * (box.height / 3)) &
          cv::Rect(0, 0, w, h);
        s.depth(board).setTo(cv::Scalar(depth + 0.73 * params.mug_width / 2.0));
      }
    }
  }
  cv::Mat dn(h, w, CV_32F);
  cvrng.fill(dn, cv::RNG::NORMAL, 0.0, params.depth_noise);
  s.depth += dn;
  cv::Mat in(h, w, CV_16S);
  cvrng.fill(in, cv::RNG::NORMAL, 0.0, 6.0);
  cv::Mat img16;
  s.image.convertTo(img16, CV_16S);
  img16 += in;
  img16.convertTo(s.image, CV_8U);
  return s;
}

}  // namespace mantis::detection
