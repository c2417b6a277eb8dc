// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INVENTORY__FIGURES_HPP_
#define MANTIS_INVENTORY__FIGURES_HPP_

/// @file
/// Figures of a desk survey: an annotated camera image per scan and a top-down map of the
/// building with the scan poses, camera fields of view and detections in map coordinates (after
/// the STAIR paper's Fig. 10).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mantis_inventory/survey_report.hpp"
#include "mantis_sim/world.hpp"

namespace mantis_inventory
{

/// The scan's image (CV_8UC3 RGB or CV_8UC1) with its ground truth (yellow; thin when not
/// counted), the detections (green = hit, red = false positive or duplicate, grey = matched an
/// ignored object) labelled "class probability", titled with the desk and detector. With
/// `baseline_detector` not empty the baseline's detections are drawn on a second copy placed to
/// the right. Returns CV_8UC3 in BGR order (for cv::imwrite).
cv::Mat annotate_scan(const cv::Mat & image, const ScanRecord & scan, const std::string & detector,
  const std::string & baseline_detector);

struct MapFigureParams
{
  double pixels_per_metre = 60.0;
  double margin_m = 0.4;            ///< white border around the walls [m]
  void validate() const;            ///< throws std::invalid_argument
};

/// Map-frame rectangle holding every wall, door and furniture footprint of `world`.
struct MapExtent
{
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};
MapExtent map_extent(const mantis_sim::World & world);

/// Image size of the map figure: the extent plus the margin on each side, at the resolution
/// (rounded up), plus a legend strip of `legend_height_px` at the bottom.
cv::Size map_figure_size(const mantis_sim::World & world, const MapFigureParams & params);
inline constexpr int kLegendHeightPx = 64;

/// The map figure (BGR): rooms (the surveyed office shaded), walls, doors, furniture; per scan
/// the base position, the camera's field-of-view wedge and the detections of the main detector
/// at their map positions (green dot = hit, red cross = error); the counted ground-truth objects
/// of the scanned views as circles; x east to the right, y north up.
cv::Mat draw_map(const mantis_sim::World & world, const SurveyReport & report,
  const MapFigureParams & params = {});

/// Pixel of map point `p` in the figure of `world` (same convention as draw_map).
cv::Point2d map_to_pixel(const mantis_sim::World & world, const MapFigureParams & params,
  const Eigen::Vector2d & p);

/// cv::imwrite with an error naming the file (std::runtime_error).
void write_png(const cv::Mat & image, const std::string & path);

}  // namespace mantis_inventory

#endif  // MANTIS_INVENTORY__FIGURES_HPP_
