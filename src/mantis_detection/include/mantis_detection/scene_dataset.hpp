// Labelled RGB-D scene datasets on disk (DATASET_FORMAT.md, "Scene datasets"): one dataset.json
// (COCO-style images + annotations, extended with per-image depth files, camera intrinsics and
// planes) next to PNG images. `mantis detect dataset` writes them from the simulator; users can
// write the same layout from their own robot's data (`mantis detect import` checks it).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/features3d.hpp"
#include "mantis_detection/model_set.hpp"

namespace mantis::detection
{

/// Format tag of dataset.json.
inline constexpr const char * kSceneDatasetFormat = "mantis_detection_dataset/1";

struct SceneLabel
{
  std::string class_name;
  Box box;                      ///< visible box, pixels, COCO layout
  double occlusion = 0.0;       ///< fraction of the object hidden by other things, [0, 1]
  bool truncated = false;       ///< the object leaves the image
  bool difficult = false;       ///< ignored by the evaluation
};

struct ScenePlane
{
  Plane plane;                  ///< n . p + d = 0, n towards the camera (up for floor / desk tops)
  bool is_floor = false;
  bool horizontal = false;
  int inliers = 0;
};

/// One scene. Images are empty when the file is absent (optional ones) or not loaded.
struct SceneRecord
{
  int id = 0;
  std::string file_name;        ///< colour image, relative to the dataset folder
  cv::Mat image;                ///< CV_8UC3 RGB or CV_8UC1
  cv::Mat depth;                ///< CV_32FC1 metres, NaN = none (the dense, fused depth)
  cv::Mat scanner_depth;        ///< CV_32FC1 metres, NaN = none (raw scanner raster)
  cv::Mat reflectance;          ///< CV_32FC1 laser stripe peak contrast (grey levels), NaN = none
  cv::Mat normals;              ///< CV_32FC3 unit normals, NaN = none
  cv::Mat plane_labels;         ///< CV_16UC1, plane index + 1, 0 = none
  CameraIntrinsics intrinsics;
  std::vector<ScenePlane> planes;
  std::vector<SceneLabel> labels;
  std::uint64_t seed = 0;       ///< generator seed (0 for imported data)

  /// The detector input (image, depth, intrinsics, floor, horizontal planes).
  SceneInput input() const;
};

/// Dataset-level metadata of dataset.json's "info" object (free-form strings).
struct SceneDatasetInfo
{
  std::string description;
  std::string generator;        ///< e.g. mantis_sim desk generator version; "" for imported data
  std::string definition;       ///< definition name (bench_office_150, ...) or ""
  std::string command;
};

struct LoadOptions
{
  bool images = true;           ///< colour + depth; false = labels and metadata only
  bool scanner_depth = false;
  bool reflectance = false;
  bool normals = false;
  bool plane_labels = false;
};

struct SceneDataset
{
  std::string folder;
  SceneDatasetInfo info;
  std::vector<std::string> classes;
  std::vector<SceneRecord> scenes;
};

/// Loads `folder`/dataset.json and the files it names. Throws std::invalid_argument naming the file,
/// the entry and the field on a missing or malformed input.
SceneDataset load_scene_dataset(const std::string & folder, const LoadOptions & options = {});

/// Writes one scene's images under `folder` (file names as set in `scene`, or derived from its id
/// when empty; `scene` is updated with them). Depth PNGs are 16-bit millimetres, 0 = none;
/// the reflectance PNG is 16-bit, contrast x 64, 0 = none.
void save_scene_images(const std::string & folder, SceneRecord & scene);

/// Writes `folder`/dataset.json for scenes whose images were saved by save_scene_images.
void save_scene_dataset_json(const std::string & folder, const SceneDatasetInfo & info,
  const std::vector<std::string> & classes, const std::vector<SceneRecord> & scenes);

/// Ground truth of all scenes (image_id = scene id) for evaluate().
std::vector<GroundTruth> ground_truth_of(const std::vector<SceneRecord> & scenes);

/// Detections of `detector` of every class of `models` on every scene (image_id = scene id,
/// score = the detector's raw score).
std::vector<Detection> detect_scenes(const ModelSet & models, const std::vector<SceneRecord> & scenes,
  const std::string & detector);

}  // namespace mantis::detection
