// Patch dictionary over image channels (Torralba et al. 2007; STAIR paper IV.A-B).
//
// Channels: intensity, gradient magnitude, depth (metres, NaN = missing) and the no-return mask (1
// where the laser scanner got no return, 0 where it did; the silhouettes of laser-dark objects and
// of the laser's shadows). A dictionary entry is
// a small template cut from a positive training window scaled to the class's canonical window,
// with its channel and its top-left position in that window. The response of an entry at a window
// is the maximum normalised cross-correlation over a 7x7 neighbourhood of that position:
// mean-normalised for intensity, gradient and the no-return mask, median-subtracted for depth (template minus its
// median, image patch minus its median) so that depth templates keep absolute size and shape.
// Responses are computed from whole-image maps (one per entry) followed by a max filter, and then
// sampled at each window's offset -- never per window. The template-independent half of every
// NCC (window norm; for depth the window median) is computed once per (channel, template size)
// and shared by all entries of that size. The detector's path (ResponseEngine::window_features)
// computes each map only over the rows and columns its candidate windows read, one row band at a
// time in reused per-thread buffers, with exactly the values of the whole-image maps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

namespace mantis::detection
{

enum class Channel : int { kIntensity = 0, kGradient = 1, kDepth = 2, kNoReturn = 3 };

/// The channel's name in messages ("intensity", "gradient", "depth", "no-return").
const char * channel_name(Channel c);

/// Channel images of one image (or pyramid level), all CV_32FC1 of the same size. `depth` and
/// `no_return` may be empty (vision-only; no scanner depth); depth's NaN marks a missing value.
struct ChannelImages
{
  cv::Mat intensity;  ///< [0, 1]
  cv::Mat gradient;   ///< Sobel gradient magnitude of intensity
  cv::Mat depth;      ///< metres, NaN = missing; empty if no depth
  cv::Mat no_return;  ///< [0, 1], 1 = no laser return (no_return_mask, resampled); empty if none
  const cv::Mat & get(Channel c) const;
};

/// Builds channels from an 8-bit gray or BGR image (or CV_32F gray in [0,1]), an optional
/// CV_32FC1 depth image of the same size and an optional CV_32FC1 no-return mask of the same size
/// (empty = none).
ChannelImages compute_channels(const cv::Mat & image, const cv::Mat & depth,
  const cv::Mat & no_return = cv::Mat());

/// The no-return mask of a scanner depth image (CV_32FC1 metres): CV_32FC1, 1 where the depth is
/// NaN or <= 0 (no laser return), 0 elsewhere. Throws std::invalid_argument for another type.
cv::Mat no_return_mask(const cv::Mat & scanner_depth);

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

/// Median filter of an 8-bit image over side x side windows (side odd), borders replicated: the
/// values of cv::medianBlur(src, dst, side). Along each row the median level is tracked from the
/// previous pixel's (counts of the window's values under and at it, updated per column), which is
/// about 3x faster than cv::medianBlur for sides 7..15 on smooth (depth) images; sides above 15
/// go to cv::medianBlur.
cv::Mat median_filter_u8(const cv::Mat & src, int side);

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
/// The template-independent half of the NCC (window norm, depth median) is computed once per
/// (channel, template size) and shared by every entry of that size.
/// The response of entry k at a window with top-left (x, y) is maps[k](y + off.y, x + off.x).
std::vector<cv::Mat> response_maps(const ChannelImages & channels, const PatchDictionary & dict);

/// Features of many windows at once (the detector's path), column-major: element
/// k * windows.size() + i is entry k's response for the window with top-left windows[i] (what
/// sample_features gives from response_maps). Each entry's map is computed only over the region
/// the windows read (their bounding box shifted by the entry's offset, plus the max filter's
/// radius; the candidates left after depth pruning), in reused per-thread buffers, and not kept.
/// Positions outside the image give 0.
std::vector<float> window_features(const ChannelImages & channels, const PatchDictionary & dict,
  const std::vector<cv::Point> & windows);

/// What the responses of every dictionary on one set of channel images share: the integral
/// images and the depth medians per template side, computed when a ResponseEngine first needs
/// them. One per image (pyramid level), handed to the engines of every dictionary scored there,
/// computes them once for all (the aspect sub-models and classes of a ModelSet). Thread-safe;
/// keeps a (shallow) copy of the images.
class ChannelCache
{
public:
  explicit ChannelCache(const ChannelImages & channels);
  ~ChannelCache();
  ChannelCache(const ChannelCache &) = delete;
  ChannelCache & operator=(const ChannelCache &) = delete;
  const ChannelImages & channels() const;
  /// Adds the no-return channel to images without one (CV_32FC1 of their size; throws
  /// std::invalid_argument otherwise, or when they have one). Not while an engine on the cache is
  /// in use.
  void add_no_return(const cv::Mat & no_return);

  struct Impl;

private:
  friend class ResponseEngine;
  std::unique_ptr<Impl> impl_;
};

/// What window_features shares between calls on one image (integral images, depth medians): build
/// it once per pyramid level and ask for the features of its windows in chunks (row bands keep
/// the temporary maps small). Holds references to `channels` and `dict`.
class ResponseEngine
{
public:
  ResponseEngine(const ChannelImages & channels, const PatchDictionary & dict);
  /// On the images of `cache`, taking the preparations from it (and adding those it lacks). The
  /// cache must outlive the engine.
  ResponseEngine(ChannelCache & cache, const PatchDictionary & dict);
  ~ResponseEngine();
  ResponseEngine(const ResponseEngine &) = delete;
  ResponseEngine & operator=(const ResponseEngine &) = delete;
  /// As the free window_features() on this engine's image.
  std::vector<float> window_features(const std::vector<cv::Point> & windows) const;
  /// The same for the `n` windows at `windows`, into `out` (resized; a buffer kept by the caller
  /// keeps its memory from call to call).
  void window_features(const cv::Point * windows, std::size_t n, std::vector<float> & out) const;

  struct Impl;

private:
  std::unique_ptr<Impl> impl_;
};

/// Feature vector (one response per entry) of the window with top-left `window_top_left`.
/// Positions outside a map give 0.
void sample_features(const std::vector<cv::Mat> & maps, const PatchDictionary & dict,
  cv::Point window_top_left, float * out);

/// Keeps only the listed entries (in the given order).
PatchDictionary select_entries(const PatchDictionary & dict, const std::vector<int> & keep);

}  // namespace mantis::detection
