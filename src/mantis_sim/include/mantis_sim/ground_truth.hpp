// EVALUATION ONLY. Ground truth of the simulated world (robot pose, object
// poses, visible boxes, door states) for scoring detectors, mapping and the
// inventory mission. Perception and planning code must not call this: it
// sees only sensor data (images, sweeps, scans, odometry).
#pragma once

#include <string>
#include <vector>

#include "mantis_sim/renderer.hpp"
#include "mantis_sim/world.hpp"

namespace mantis_sim::evaluation
{

struct ObjectTruth
{
  std::string id;
  std::string object_class;
  Pose3D pose;          ///< map frame
  std::string support;  ///< furniture or wall id
  std::string room;     ///< room containing the object ("" if none)
};

struct DoorTruth
{
  std::string id;
  double open_angle = 0.0;
  bool latched = false;
  bool locked = false;
};

struct GroundTruth
{
  Pose2D robot;                      ///< true base pose (map frame)
  std::vector<ObjectTruth> objects;
  std::vector<DoorTruth> doors;
  std::vector<ObjectBox> boxes;      ///< visible boxes of the given render (empty without one)
};

/// Snapshot of the truth. `render` (optional) contributes its object boxes.
GroundTruth ground_truth(const World& world, const Pose2D& robot, const RenderResult* render = nullptr);

/// Objects of `object_class` in `world` (e.g. the 25 mugs of office4).
std::vector<ObjectTruth> objects_of_class(const World& world, const std::string& object_class);

}  // namespace mantis_sim::evaluation
