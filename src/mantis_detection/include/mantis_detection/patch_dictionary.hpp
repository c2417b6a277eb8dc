// Patch dictionary over image channels (Torralba et al. 2007; STAIR paper IV.A-B).
//
// Channels: intensity, gradient magnitude and depth (metres, NaN = missing). A dictionary entry is
// a small template cut from a positive training window scaled to the class's canonical window,
// with its channel and its top-left position in that window. The response of an entry at a window
// is the maximum normalised cross-correlation over a 7x7 neighbourhood of that position:
// mean-normalised for intensity and gradient, median-subtracted for depth (template minus its
// median, image patch minus its median) so that depth templates keep absolute size and shape.
// Responses are computed from whole-image maps (one per entry) followed by a max filter, and then
// sampled at each window's offset -- never per window.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace mantis::detection
{

enum class Channel : int { kIntensity = 0, kGradient = 1, kDepth = 2 };

/// Channel images of one image (or pyramid level), all CV_32FC1 of the same size. `depth` may be
/// empty (vision-only); when present NaN marks a missing return.
struct ChannelImages
{
  cv::Mat intensity;  ///< [0, 1]
  cv::Mat gradient;   ///< Sobel gradient magnitude of intensity
  cv::Mat depth;      ///< metres, NaN = missing; empty if no depth
  const cv::Mat & get(Channel c) const;
};

/// Builds channels from an 8-bit gray or BGR image (or CV_32F gray in [0,1]) and an optional
/// CV_32FC1 depth image of the same size (empty = none).
ChannelImages compute_channels(const cv::Mat & image, const cv::Mat & depth);

struct PatchEntry
{
  Channel channel = Channel::kIntensity;
  cv::Mat patch;           ///< CV_32FC1 template
  cv::Point offset;        ///< top-left of the template in the canonical window
};

struct PatchDictionary
{
  cv::Size window;                 ///< canonical window size of the class
  std::vector<PatchEntry> entries;
};

struct DictionaryParams
{
  int num_patches = 60;
  int min_patch_size = 4;      ///< side length range in pixels (square templates)
  int max_patch_size = 12;
  std::vector<Channel> channels = {Channel::kIntensity, Channel::kGradient};
  /// Templates with a standard deviation below this (in channel units, depth in metres) carry no
  /// structure and are re-drawn.
  double min_patch_std_intensity = 0.02;
  double min_patch_std_depth = 0.003;
  std::uint64_t seed = 1;
};

void validate(const DictionaryParams & params);

/// Draws `num_patches` entries from positive windows (each a ChannelImages of exactly `window`
/// size): random window, channel, size and position. Deterministic for a given seed.
PatchDictionary build_dictionary(
  const std::vector<ChannelImages> & positive_windows, cv::Size window,
  const DictionaryParams & params);

/// Side of the max-filter neighbourhood (7x7) and the radius it implies.
inline constexpr int kNeighbourhood = 7;
inline constexpr int kNeighbourhoodRadius = kNeighbourhood / 2;

/// How ncc_map finds the image median of each depth window: kQuantised (256 levels over the
/// image's depth range, median filter; fast, used by the detector) or kExact (per-position
/// selection; slow, for checking).
enum class DepthMedian { kQuantised, kExact };

/// Raw (not max-filtered) NCC map of one template over one channel image: element (y, x) is the
/// score of the template placed with its top-left at (x, y); size (W - w + 1) x (H - h + 1).
/// Intensity/gradient: TM_CCOEFF_NORMED (0 where the image patch is flat). Depth: median-subtracted
/// NCC; NaN is replaced by the image's median valid depth; 0 where the image patch has a standard
/// deviation below `min_depth_std`. The image median per position is computed on depth quantised
/// to 256 levels over the image's depth range (see ncc_depth_reference for the exact definition).
cv::Mat ncc_map(const cv::Mat & image, const cv::Mat & templ, Channel channel,
  double min_depth_std = 0.003, DepthMedian median = DepthMedian::kQuantised);

/// Direct per-position reference for ncc_map (slow; for tests).
double ncc_reference(const cv::Mat & image, const cv::Mat & templ, cv::Point top_left,
  Channel channel, double min_depth_std = 0.003);

/// Response maps of every dictionary entry on one image: ncc_map followed by a 7x7 max filter.
/// The response of entry k at a window with top-left (x, y) is maps[k](y + off.y, x + off.x).
std::vector<cv::Mat> response_maps(const ChannelImages & channels, const PatchDictionary & dict);

/// Feature vector (one response per entry) of the window with top-left `window_top_left`.
/// Positions outside a map give 0.
void sample_features(const std::vector<cv::Mat> & maps, const PatchDictionary & dict,
  cv::Point window_top_left, float * out);

/// Keeps only the listed entries (in the given order).
PatchDictionary select_entries(const PatchDictionary & dict, const std::vector<int> & keep);

}  // namespace mantis::detection
