// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_inventory/figures.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include "mantis_sim/map_export.hpp"

namespace mantis_inventory
{
namespace
{

const cv::Scalar kHit(60, 170, 40);        // BGR
const cv::Scalar kError(40, 40, 220);
const cv::Scalar kIgnored(150, 150, 150);
const cv::Scalar kTruth(0, 210, 240);

std::string label(const DetectedObject & d)
{
  char b[64];
  std::snprintf(b, sizeof(b), "%s %.2f", d.class_name.c_str(), d.probability);
  return b;
}

cv::Scalar colour_of(Outcome o)
{
  switch (o) {
    case Outcome::kHit: return kHit;
    case Outcome::kIgnored: return kIgnored;
    default: return kError;
  }
}

cv::Rect to_rect(const Box & b)
{
  return cv::Rect(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y)),
           static_cast<int>(std::lround(b.w)), static_cast<int>(std::lround(b.h)));
}

void put_text(cv::Mat & img, const std::string & text, cv::Point at, const cv::Scalar & colour,
  double scale = 0.45)
{
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  at.x = std::clamp(at.x, 0, std::max(0, img.cols - s.width));
  at.y = std::clamp(at.y, s.height + 2, img.rows - 2);
  cv::rectangle(img, cv::Point(at.x, at.y - s.height - 2), cv::Point(at.x + s.width, at.y + baseline),
    cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

cv::Mat draw_scan(const cv::Mat & bgr, const ScanRecord & scan, const std::vector<DetectedObject> & ds,
  const ScanMatch & m, const std::string & detector)
{
  cv::Mat img = bgr.clone();
  for (const TruthObject & t : scan.truth) {
    cv::rectangle(img, to_rect(t.box), kTruth, t.counted ? 2 : 1);
  }
  for (size_t i = 0; i < ds.size(); ++i) {
    const Outcome o = i < m.detections.size() ? m.detections[i].outcome : Outcome::kFalsePositive;
    const cv::Rect r = to_rect(ds[i].box);
    cv::rectangle(img, r, colour_of(o), 2);
    put_text(img, label(ds[i]), cv::Point(r.x, r.y - 3), colour_of(o));
  }
  char title[160];
  std::snprintf(title, sizeof(title), "%s pose %d  -  %s", scan.desk.c_str(), scan.pose, detector.c_str());
  put_text(img, title, cv::Point(4, 18), cv::Scalar(255, 255, 255), 0.55);
  return img;
}

}  // namespace

cv::Mat annotate_scan(const cv::Mat & image, const ScanRecord & scan, const std::string & detector,
  const std::string & baseline_detector)
{
  cv::Mat bgr;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  } else if (image.type() == CV_8UC1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else {
    throw std::invalid_argument("annotate_scan: image must be CV_8UC3 (RGB) or CV_8UC1");
  }
  cv::Mat out = draw_scan(bgr, scan, scan.detections, scan.match, detector);
  if (!baseline_detector.empty()) {
    cv::Mat both;
    cv::hconcat(out, draw_scan(bgr, scan, scan.baseline, scan.baseline_match, baseline_detector + " (2-D)"),
      both);
    out = both;
  }
  return out;
}

void MapFigureParams::validate() const
{
  if (!(pixels_per_metre > 0.0 && pixels_per_metre <= 1000.0)) {
    throw std::invalid_argument("MapFigureParams: pixels_per_metre must be in (0, 1000], got " +
            std::to_string(pixels_per_metre));
  }
  if (!(margin_m >= 0.0)) {throw std::invalid_argument("MapFigureParams: margin_m must be >= 0");}
}

namespace
{

std::array<Eigen::Vector2d, 4> corners(const mantis_sim::Box2D & b)
{
  const Eigen::Vector2d u(std::cos(b.yaw), std::sin(b.yaw));
  const Eigen::Vector2d v(-u.y(), u.x());
  return {b.center + u * b.half.x() + v * b.half.y(), b.center - u * b.half.x() + v * b.half.y(),
    b.center - u * b.half.x() - v * b.half.y(), b.center + u * b.half.x() - v * b.half.y()};
}

std::vector<mantis_sim::Box2D> footprints(const mantis_sim::World & world)
{
  std::vector<mantis_sim::Box2D> all = mantis_sim::static_footprints(world);
  for (size_t d = 0; d < world.doors.size(); ++d) {
    all.push_back(mantis_sim::door_leaf_footprint(world, d, world.doors[d].open_angle));
  }
  return all;
}

}  // namespace

MapExtent map_extent(const mantis_sim::World & world)
{
  MapExtent e;
  e.min = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  e.max = -e.min;
  for (const auto & b : footprints(world)) {
    for (const auto & c : corners(b)) {
      e.min = e.min.cwiseMin(c);
      e.max = e.max.cwiseMax(c);
    }
  }
  for (const auto & r : world.rooms) {
    e.min = e.min.cwiseMin(r.min);
    e.max = e.max.cwiseMax(r.max);
  }
  if (!std::isfinite(e.min.x())) {
    throw std::invalid_argument("map_extent: world '" + world.name + "' has no walls, furniture or rooms");
  }
  return e;
}

cv::Size map_figure_size(const mantis_sim::World & world, const MapFigureParams & params)
{
  params.validate();
  const MapExtent e = map_extent(world);
  const Eigen::Vector2d span = e.max - e.min + Eigen::Vector2d::Constant(2 * params.margin_m);
  return cv::Size(static_cast<int>(std::ceil(span.x() * params.pixels_per_metre - 1e-9)),
           static_cast<int>(std::ceil(span.y() * params.pixels_per_metre - 1e-9)) + kLegendHeightPx);
}

cv::Point2d map_to_pixel(const mantis_sim::World & world, const MapFigureParams & params,
  const Eigen::Vector2d & p)
{
  const MapExtent e = map_extent(world);
  const double top = e.max.y() + params.margin_m;
  return {(p.x() - (e.min.x() - params.margin_m)) * params.pixels_per_metre,
    (top - p.y()) * params.pixels_per_metre};
}

cv::Mat draw_map(const mantis_sim::World & world, const SurveyReport & report, const MapFigureParams & params)
{
  const cv::Size size = map_figure_size(world, params);
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const MapExtent e = map_extent(world);
  const double ppm = params.pixels_per_metre;
  const auto px = [&](const Eigen::Vector2d & p) {
      return cv::Point(static_cast<int>(std::lround((p.x() - (e.min.x() - params.margin_m)) * ppm)),
               static_cast<int>(std::lround((e.max.y() + params.margin_m - p.y()) * ppm)));
    };
  const auto poly = [&](const mantis_sim::Box2D & b, const cv::Scalar & c, int thickness) {
      std::vector<cv::Point> pts;
      for (const auto & q : corners(b)) {pts.push_back(px(q));}
      if (thickness < 0) {
        cv::fillConvexPoly(img, pts, c, cv::LINE_AA);
      } else {
        cv::polylines(img, pts, true, c, thickness, cv::LINE_AA);
      }
    };
  for (const auto & r : world.rooms) {
    const cv::Scalar c = r.id == report.office ? cv::Scalar(215, 235, 250) :
      (r.kind == "corridor" ? cv::Scalar(235, 235, 235) : cv::Scalar(245, 245, 245));
    cv::rectangle(img, px(Eigen::Vector2d(r.min.x(), r.max.y())), px(Eigen::Vector2d(r.max.x(), r.min.y())),
      c, cv::FILLED);
    put_text(img, r.id, px(Eigen::Vector2d(r.min.x() + 0.1, r.max.y() - 0.25)), cv::Scalar(90, 90, 90), 0.4);
  }
  // Fields of view under everything else.
  for (const ScanRecord & s : report.scans) {
    const Eigen::Vector2d c(s.camera.x, s.camera.y);
    std::vector<cv::Point> wedge{px(c)};
    for (int k = 0; k <= 16; ++k) {
      const double a = s.camera.yaw - 0.5 * s.camera.hfov + s.camera.hfov * k / 16.0;
      wedge.push_back(px(c + s.camera.range * Eigen::Vector2d(std::cos(a), std::sin(a))));
    }
    cv::Mat layer = img.clone();
    cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{wedge}, cv::Scalar(120, 220, 255), cv::LINE_AA);
    cv::addWeighted(layer, 0.45, img, 0.55, 0.0, img);
  }
  for (const auto & b : footprints(world)) {
    if (b.kind == "wall") {
      poly(b, cv::Scalar(30, 30, 30), -1);
    } else if (b.kind == "door") {
      poly(b, cv::Scalar(60, 110, 160), -1);
    } else {
      poly(b, cv::Scalar(80, 120, 150), 1);
    }
  }
  const int r_obj = std::max(3, static_cast<int>(std::lround(0.06 * ppm)));
  for (const ScanRecord & s : report.scans) {
    for (const TruthObject & t : s.truth) {
      if (t.counted && std::isfinite(t.p_map.x())) {
        cv::circle(img, px(t.p_map.head<2>()), r_obj + 2, kTruth, 2, cv::LINE_AA);
      }
    }
  }
  for (const ScanRecord & s : report.scans) {
    const Eigen::Vector2d base(s.base_x, s.base_y);
    const int r_base = std::max(4, static_cast<int>(std::lround(0.22 * ppm)));
    cv::circle(img, px(base), r_base, cv::Scalar(180, 90, 30), 2, cv::LINE_AA);
    cv::line(img, px(base), px(base + 0.3 * Eigen::Vector2d(std::cos(s.base_yaw), std::sin(s.base_yaw))),
      cv::Scalar(180, 90, 30), 2, cv::LINE_AA);
    for (size_t i = 0; i < s.detections.size(); ++i) {
      const DetectedObject & d = s.detections[i];
      if (!d.has_position) {continue;}
      const Outcome o = i < s.match.detections.size() ? s.match.detections[i].outcome : Outcome::kFalsePositive;
      const cv::Point p = px(d.p_map.head<2>());
      if (o == Outcome::kHit || o == Outcome::kIgnored) {
        cv::circle(img, p, r_obj, colour_of(o), cv::FILLED, cv::LINE_AA);
      } else {
        cv::line(img, p + cv::Point(-r_obj, -r_obj), p + cv::Point(r_obj, r_obj), kError, 2, cv::LINE_AA);
        cv::line(img, p + cv::Point(-r_obj, r_obj), p + cv::Point(r_obj, -r_obj), kError, 2, cv::LINE_AA);
      }
      put_text(img, d.class_name, p + cv::Point(r_obj + 2, -r_obj), colour_of(o), 0.35);
    }
  }
  // Legend.
  const int y0 = size.height - kLegendHeightPx;
  cv::rectangle(img, cv::Point(0, y0), cv::Point(size.width, size.height), cv::Scalar(255, 255, 255), cv::FILLED);
  int x = 10;
  const auto entry = [&](const std::string & text, const cv::Scalar & c, int kind) {
      const cv::Point p(x + 6, y0 + 22);
      if (kind == 0) {cv::circle(img, p, 5, c, cv::FILLED, cv::LINE_AA);}
      if (kind == 1) {
        cv::line(img, p + cv::Point(-5, -5), p + cv::Point(5, 5), c, 2);
        cv::line(img, p + cv::Point(-5, 5), p + cv::Point(5, -5), c, 2);
      }
      if (kind == 2) {cv::circle(img, p, 7, c, 2, cv::LINE_AA);}
      if (kind == 3) {cv::rectangle(img, p - cv::Point(7, 5), p + cv::Point(7, 5), c, cv::FILLED);}
      cv::putText(img, text, p + cv::Point(12, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(20, 20, 20), 1,
        cv::LINE_AA);
      x += 24 + static_cast<int>(text.size()) * 8;
    };
  entry("hit", kHit, 0);
  entry("false positive", kError, 1);
  entry("object (truth)", kTruth, 2);
  entry("camera view", cv::Scalar(120, 220, 255), 3);
  const std::string caption = report.detector + " detections, " + std::to_string(report.scans.size()) +
    " scans of " + (report.office.empty() || report.office == "all" ? std::string("every office") : report.office);
  cv::putText(img, caption, cv::Point(10, y0 + 50), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1,
    cv::LINE_AA);
  return img;
}

void write_png(const cv::Mat & image, const std::string & path)
{
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception & e) {
    throw std::runtime_error("write_png: cannot write '" + path + "': " + e.what());
  }
  if (!ok) {throw std::runtime_error("write_png: cannot write '" + path + "'");}
}

}  // namespace mantis_inventory
