// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_RUNTIME__TF_BUFFER_HPP_
#define MANTIS_RUNTIME__TF_BUFFER_HPP_

/// @file
/// A transform tree with time-interpolated lookup, as tf2's BufferCore: every frame has one
/// parent; dynamic transforms are kept for `cache_time` and interpolated (linear translation,
/// slerp rotation); static transforms hold at all times. Independent of nodes: the TF
/// listener feeds it from /tf and /tf_static.
///
/// Naming follows the frames-in-names convention: lookup("map", "camera_optical_frame", t)
/// returns T_map_camera, which maps camera-frame points into the map frame.

#include <Eigen/Geometry>

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry_msgs/msg/transform_stamped.hpp"

namespace mantis
{

/// A lookup that cannot be answered; the message says which frames and why (unknown frame,
/// not connected, or the time is outside the cached data).
class TfLookupError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

class TfBuffer
{
public:
  /// Time stamps are nanoseconds of the ROS clock; 0 in a lookup means "latest common time".
  explicit TfBuffer(std::chrono::nanoseconds cache_time = std::chrono::seconds(10));

  /// Adds a transform (parent = header.frame_id, child = child_frame_id). Throws
  /// std::invalid_argument for empty or equal frame names, a non-finite value or a
  /// zero quaternion (the message names the frames).
  void set_transform(const geometry_msgs::msg::TransformStamped & t, bool is_static);

  /// T_target_source at time_ns (0 = latest time all transforms on the path have).
  Eigen::Isometry3d lookup(const std::string & target, const std::string & source,
    int64_t time_ns = 0) const;
  /// The same as a message stamped with the time used.
  geometry_msgs::msg::TransformStamped lookup_transform(const std::string & target,
    const std::string & source, int64_t time_ns = 0) const;

  bool can_transform(const std::string & target, const std::string & source, int64_t time_ns = 0,
    std::string * why = nullptr) const;

  std::vector<std::string> frames() const;
  /// Drops every dynamic transform (e.g. after a jump back in sim time).
  void clear();

private:
  struct Sample
  {
    int64_t stamp;
    Eigen::Vector3d translation;
    Eigen::Quaterniond rotation;
  };
  struct Frame
  {
    std::string parent;
    bool is_static = false;
    std::vector<Sample> samples;   // sorted by stamp
  };

  Eigen::Isometry3d lookup_locked(const std::string & target, const std::string & source,
    int64_t time_ns, int64_t * used) const;
  // T_parent_child of `frame` at time; throws TfLookupError.
  Eigen::Isometry3d edge(const std::string & frame, const Frame & f, int64_t time,
    const std::string & target, const std::string & source) const;
  std::vector<std::string> chain_to_root(const std::string & frame) const;
  int64_t latest_common_time(const std::vector<std::string> & a, std::size_t a_len,
    const std::vector<std::string> & b, std::size_t b_len) const;

  std::chrono::nanoseconds cache_time_;
  mutable std::mutex mutex_;
  std::map<std::string, Frame> frames_;   // by child frame id
};

/// Conversions between messages and Eigen.
Eigen::Isometry3d to_eigen(const geometry_msgs::msg::Transform & t);
geometry_msgs::msg::Transform to_msg(const Eigen::Isometry3d & T);

}  // namespace mantis

#endif  // MANTIS_RUNTIME__TF_BUFFER_HPP_
