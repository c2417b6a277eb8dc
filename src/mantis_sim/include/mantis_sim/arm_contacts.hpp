// Arm-world contacts: the arm's link collision shapes (ArmModel::collisions) against
// the world's walls (doorways cut out), furniture (the boxes the renderer builds:
// desk tops, legs, shelf boards...) and door leaves at their current angles, checked
// with FCL (hidden behind a pimpl). Objects on surfaces are not obstacles here.
//
//   mantis_sim::ArmCollisionChecker checker(world, model);
//   for (const auto& c : checker.check(T_map_base, arm.positions())) { ... c.link, c.obstacle_id ... }
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "mantis_sim/arm.hpp"
#include "mantis_sim/world.hpp"

namespace mantis_sim
{

struct ArmContact
{
  std::string link;           ///< arm link touching
  std::string obstacle_id;    ///< wall, furniture, door or object id
  std::string obstacle_kind;  ///< "wall", "furniture", "door" or "object" (oriented mesh bounds)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< a contact point (map frame)
  double penetration_depth = 0.0;                      ///< [m]
};

class ArmCollisionChecker
{
public:
  /// `world` is borrowed (door angles are read at every check) and must outlive the checker;
  /// walls and furniture are taken once. `model` is copied.
  ArmCollisionChecker(const World& world, const ArmModel& model);
  ~ArmCollisionChecker();
  ArmCollisionChecker(const ArmCollisionChecker&) = delete;
  ArmCollisionChecker& operator=(const ArmCollisionChecker&) = delete;

  /// Contacts of the arm at joint positions `q` with the base at `T_map_base` (base_link -> map),
  /// at most one per (link, obstacle) pair, sorted by link then obstacle id.
  std::vector<ArmContact> check(const Eigen::Isometry3d& T_map_base, const std::vector<double>& q) const;

  /// Number of static obstacle boxes (walls and furniture parts).
  size_t static_obstacle_count() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis_sim
