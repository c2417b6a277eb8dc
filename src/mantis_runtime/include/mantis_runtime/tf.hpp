// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_RUNTIME__TF_HPP_
#define MANTIS_RUNTIME__TF_HPP_

/// @file
/// TF on topics, as tf2_ros: broadcasters publish tf2_msgs/msg/TFMessage on /tf (reliable,
/// keep_last 100) and /tf_static (reliable, transient-local, keep_last 1, every static
/// transform ever sent in one message, so late joiners get them all); the listener feeds a
/// TfBuffer from both.
///
///   mantis::TfBuffer buffer;
///   mantis::TransformListener listener(buffer, *node);
///   Eigen::Isometry3d T_map_camera = buffer.lookup("map", "camera_optical_frame", stamp_ns);

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "geometry_msgs/msg/transform_stamped.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/tf_buffer.hpp"
#include "tf2_msgs/msg/tf_message.hpp"

namespace mantis
{

QoS TfQoS();
QoS TfStaticQoS();

class TransformBroadcaster
{
public:
  explicit TransformBroadcaster(Node & node);
  void send(const geometry_msgs::msg::TransformStamped & t);
  void send(const std::vector<geometry_msgs::msg::TransformStamped> & ts);

private:
  std::shared_ptr<Publisher<tf2_msgs::msg::TFMessage>> pub_;
};

class StaticTransformBroadcaster
{
public:
  explicit StaticTransformBroadcaster(Node & node);
  /// Adds or replaces (by child frame) and republishes the whole static set.
  void send(const geometry_msgs::msg::TransformStamped & t);
  void send(const std::vector<geometry_msgs::msg::TransformStamped> & ts);

private:
  std::shared_ptr<Publisher<tf2_msgs::msg::TFMessage>> pub_;
  std::mutex mutex_;
  std::map<std::string, geometry_msgs::msg::TransformStamped> by_child_;
};

/// Subscribes /tf and /tf_static on `node` and writes into `buffer`. Malformed transforms
/// (empty frames, non-finite values) are dropped and counted.
class TransformListener
{
public:
  TransformListener(TfBuffer & buffer, Node & node);
  uint64_t rejected() const {return rejected_;}

private:
  void add(const tf2_msgs::msg::TFMessage & msg, bool is_static);

  TfBuffer & buffer_;
  Logger logger_;
  std::shared_ptr<Subscription<tf2_msgs::msg::TFMessage>> tf_sub_, static_sub_;
  std::atomic<uint64_t> rejected_{0};
};

}  // namespace mantis

#endif  // MANTIS_RUNTIME__TF_HPP_
