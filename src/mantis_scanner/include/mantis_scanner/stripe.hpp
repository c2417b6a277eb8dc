// Sub-pixel laser-stripe extraction, one sample per image row.
//
// The laser line is assumed to run roughly along the image columns (a vertical line), so each
// row crosses it once. Per row: the laser channel is taken from the image (optionally minus an
// ambient frame or a running background), the strongest peak is located, tested for contrast
// against its local background, for blooming (a long saturated run), for width (FWHM) and for
// a competing second peak, and its centre is refined to sub-pixel precision by a thresholded
// centroid or a three-point Gaussian (log-parabola) fit. A peak that saturates the laser channel
// of a colour frame is flat-topped, and both estimators lock it onto pixel centres (up to
// +-0.16 px on a narrow stripe); its centre is then taken from another colour channel that sees
// the laser attenuated and does not saturate there (saturation_fallback).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace mantis_scanner
{

/// Which image signal carries the laser.
enum class LaserChannel
{
  kGray,         ///< single-channel input, or the BGR luminance
  kBlue,
  kGreen,
  kRed,
  kGreenExcess,  ///< G - (R + B) / 2, clamped at 0: a green laser on a white or grey scene
  kRedExcess,    ///< R - (G + B) / 2
};

enum class SubpixelMethod
{
  kCentroid,  ///< centroid of (signal - threshold) over the window
  kGaussian,  ///< log-parabola through the peak and its two neighbours
};

/// Outcome for one image row.
enum class RowStatus : std::uint8_t
{
  kFound = 0,
  kNoPeak,      ///< nothing above min_contrast
  kCompeting,   ///< a second peak of comparable contrast elsewhere on the row
  kBlooming,    ///< saturated run longer than max_saturated_run
  kTooWide,     ///< FWHM above max_width_px (grazing incidence, blur, reflections)
  kOutsideRoi,  ///< the row was excluded by the column ranges given
};

const char * to_string(RowStatus status);

struct StripeParams
{
  LaserChannel channel = LaserChannel::kGreen;
  SubpixelMethod method = SubpixelMethod::kCentroid;
  /// Half width of the centroid window, px.
  int window_half_width = 5;
  /// Minimum peak height above the local background, grey levels.
  double min_contrast = 20.0;
  /// Centroid weights are (s - bg - centroid_threshold * contrast)+ ; 0..1.
  double centroid_threshold = 0.25;
  /// Local background: mean of 3 px at +-background_offset_px beyond the peak's plateau (the
  /// smaller side). Widths are measured against it, so it must exceed the widest stripe, px.
  int background_offset_px = 8;
  /// A row is rejected when a peak further than competing_exclusion_px from the main one has
  /// contrast >= competing_peak_ratio * main contrast.
  double competing_peak_ratio = 0.5;
  int competing_exclusion_px = 10;
  /// Values >= saturation_level count as saturated (in the raw laser channel).
  int saturation_level = 250;
  /// Longest accepted run of saturated pixels at the peak, px.
  int max_saturated_run = 10;
  /// Largest accepted full width at half maximum, px.
  double max_width_px = 20.0;
  /// > 0: white top-hat along the row with this width (signal minus its morphological opening),
  /// which removes structures wider than the stripe (checkerboard squares, bright objects) when
  /// no ambient frame exists. Costs a full-frame filter; 0 = off. px, odd.
  int tophat_width_px = 0;
  /// Colour frames with a single-colour laser channel (blue, green or red) and a colour ambient
  /// frame (set_ambient; the other channels hold the scene too, so they need it): when the peak
  /// saturates that channel (raw >= saturation_level), the sub-pixel centre comes from a
  /// three-point Gaussian fit in the other colour channel that has the larger unsaturated peak
  /// (a green laser also reaches the red and blue pixels, attenuated), provided its contrast is
  /// at least fallback_min_contrast. Contrast, width and peak stay those of the laser channel.
  bool saturation_fallback = true;
  double fallback_min_contrast = 8.0;

  /// Throws std::invalid_argument naming the first bad member.
  void validate() const;
};

/// The stripe found in one frame: per row the sub-pixel column (NaN when not found), the peak
/// contrast above background, the FWHM in px, the peak signal value and the status.
struct StripeProfile
{
  std::vector<float> column;
  std::vector<float> contrast;
  std::vector<float> width;
  std::vector<float> peak;
  std::vector<RowStatus> status;

  void resize(int rows);
  int rows() const {return static_cast<int>(column.size());}
  int found_count() const;
  bool found(int row) const {return status[static_cast<size_t>(row)] == RowStatus::kFound;}
};

/// Column range [begin, end) to search in one row; end <= begin skips the row.
struct ColumnRange
{
  int begin = 0;
  int end = 0;
};

class StripeExtractor
{
public:
  explicit StripeExtractor(const StripeParams & params = {});

  const StripeParams & params() const {return params_;}

  /// An image of the scene without the laser (same size and type as the frames), subtracted
  /// from every frame; an empty Mat removes it.
  void set_ambient(const cv::Mat & ambient_bgr_or_gray);
  /// Updates a running background with the frame's laser channel: every pixel further than
  /// `exclusion_px` from the stripe found in that row is blended with weight alpha (0..1).
  /// From then on the background is subtracted like an ambient frame.
  void update_running_background(
    const cv::Mat & frame, const StripeProfile & profile, float alpha, int exclusion_px = 12);
  bool has_background() const {return !background_.empty();}

  /// Extracts the stripe of a CV_8UC3 (BGR) or CV_8UC1 frame. `ranges`, when given, holds one
  /// column range per row (a region of interest). Rows are split over `threads` workers
  /// (cv::parallel_for_); the result does not depend on the thread count.
  void extract(
    const cv::Mat & frame, StripeProfile & out, const std::vector<ColumnRange> * ranges = nullptr,
    int threads = 1) const;
  StripeProfile extract(const cv::Mat & frame) const;
  /// Rows [row_begin, row_end) only, into an `out` already sized to the frame's rows (for callers
  /// that split the rows over their own workers). No argument checks beyond extract()'s.
  void extract_rows(
    const cv::Mat & frame, StripeProfile & out, const std::vector<ColumnRange> * ranges, int row_begin,
    int row_end) const;

  /// Writes the laser signal (channel minus background) of a frame, CV_8UC1.
  void laser_signal(const cv::Mat & frame, cv::Mat & signal) const;

  /// Result of the peak analysis of one row.
  struct RowResult
  {
    float column = 0.0f;  ///< NaN unless status == kFound
    float contrast = 0.0f;
    float width = 0.0f;
    float peak = 0.0f;
    RowStatus status = RowStatus::kNoPeak;
    bool saturated = false;  ///< the raw laser channel is saturated at the peak
  };
  /// The per-row peak analysis on a prepared row: `signal` (laser channel minus background) and
  /// `raw` (laser channel) are indexed by column and valid on [valid_begin, valid_end); the peak
  /// is searched on [begin, end) (inside the valid span).
  RowResult analyse_row(
    const std::uint8_t * signal, const std::uint8_t * raw, int valid_begin, int valid_end, int begin,
    int end) const;

  /// Throws std::invalid_argument unless the frame is a non-empty CV_8UC1/CV_8UC3 image of the
  /// background's size (when one is set).
  void check_frame(const cv::Mat & frame) const;

private:
  /// The saturation fallback for row y of a 3-channel frame: replaces r.column when another
  /// colour channel gives an unsaturated three-point Gaussian fit near it.
  void refine_saturated(const cv::Mat & frame, int y, RowResult & r) const;

  StripeParams params_;
  cv::Mat background_;      // CV_8UC1 laser-channel background, or empty
  cv::Mat ambient_bgr_;     // CV_8UC3 ambient frame (set_ambient with a colour image), or empty
  cv::Mat background_acc_;  // CV_32FC1 running-background accumulator
};

}  // namespace mantis_scanner
