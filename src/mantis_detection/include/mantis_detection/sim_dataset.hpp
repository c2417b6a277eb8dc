// Simulated desk-scene datasets (library mantis_detection_simdata; links mantis_sim, mantis_scanner
// and mantis_fusion -- the core mantis_detection library does not).
//
// Scene k of a dataset with first seed S has seed S + k. From it: a procedural office world
// (mantis_sim generate_world with that seed), one of its desks and scan poses with a seeded jitter
// of the base pose, seeded lighting (light and ambient scale, exposure). The scanner sweep is
// simulated (LaserSweep) and processed by the real SweepProcessor with the stage calibration the
// ScannerDriver loads (sim_camera.yaml, sim_laser.yaml; planes from the encoder ticks as the
// driver does), then fused as FusionNode does (MRF depth, normals, planes, floor from the
// up direction). Labels are the renderer's visible boxes of mugs, paper cups ("cup") and staplers,
// with occlusion and truncation.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mantis_detection/scene_dataset.hpp"

namespace mantis::detection
{

/// Version of the scene recipe below; definition files name it and must match.
inline constexpr const char * kSimDeskGeneratorVersion = "mantis_sim_desk_scenes/1";

struct SimDatasetParams
{
  std::uint64_t seed = 1;         ///< scene k uses seed + k
  int scenes = 10;
  int world_offices = 1;          ///< offices of each generated world
  int frames = 600;               ///< laser frames per sweep
  int mugs_per_office = 6;
  int cups_per_office = 4;
  int staplers_per_office = 3;
  int distractors_per_desk = 4;
  double pose_jitter_m = 0.12;    ///< uniform +- on the scan pose x and y
  double yaw_jitter_rad = 0.15;   ///< uniform +- on the scan pose yaw
  /// Fusion, as FusionNode's defaults: MRF smoothness 10, one thread, and a budget -- here
  /// `mrf_max_cg_iterations` full-scale CG iterations (about what FusionNode's 0.15 s buy on this
  /// machine; an iteration budget, unlike a time budget, keeps datasets reproducible).
  double smoothness_weight = 10.0;
  long mrf_max_cg_iterations = 200;
  int min_plane_inliers = 800;
  std::vector<double> up_in_camera{0.0, -0.852, -0.523};
  /// Labels smaller than this (either side, pixels) or more occluded than `difficult_occlusion`
  /// are marked difficult (ignored by the evaluation).
  int min_box_side = 12;
  double difficult_occlusion = 0.6;
  std::string camera_info_file;   ///< default: the installed sim_camera.yaml
  std::string laser_file;         ///< default: the installed sim_laser.yaml
  int threads = 2;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// A frozen dataset definition (config/datasets/*.yaml): name, generator version and params.
struct DatasetDefinition
{
  std::string name;
  std::string generator;          ///< must equal kSimDeskGeneratorVersion
  std::string description;
  SimDatasetParams params;
};

/// Reads a definition file; throws std::invalid_argument naming the file and field.
DatasetDefinition load_dataset_definition(const std::string & path);

/// Generates one scene (id = index within the dataset).
SceneRecord generate_sim_scene(const SimDatasetParams & params, int index);

/// Generates every scene, writes images as it goes and dataset.json at the end. `progress` (may
/// be empty) is called after each scene with (done, total, seconds for that scene).
void generate_sim_dataset(const SimDatasetParams & params, const std::string & folder,
  const SceneDatasetInfo & info,
  const std::function<void(int, int, double)> & progress = {});

}  // namespace mantis::detection
