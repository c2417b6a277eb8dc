// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_runtime/tf.hpp"

#include <stdexcept>

#include "mantis_runtime/logging.hpp"

namespace mantis
{

QoS TfQoS() {return QoS(100).reliable();}
QoS TfStaticQoS() {return QoS(1).reliable().transient_local();}

TransformBroadcaster::TransformBroadcaster(Node & node)
: pub_(node.create_publisher<tf2_msgs::msg::TFMessage>("/tf", TfQoS())) {}

void TransformBroadcaster::send(const geometry_msgs::msg::TransformStamped & t)
{
  send(std::vector<geometry_msgs::msg::TransformStamped>{t});
}

void TransformBroadcaster::send(const std::vector<geometry_msgs::msg::TransformStamped> & ts)
{
  auto msg = std::make_unique<tf2_msgs::msg::TFMessage>();
  msg->transforms = ts;
  pub_->publish(std::move(msg));
}

StaticTransformBroadcaster::StaticTransformBroadcaster(Node & node)
: pub_(node.create_publisher<tf2_msgs::msg::TFMessage>("/tf_static", TfStaticQoS())) {}

void StaticTransformBroadcaster::send(const geometry_msgs::msg::TransformStamped & t)
{
  send(std::vector<geometry_msgs::msg::TransformStamped>{t});
}

void StaticTransformBroadcaster::send(const std::vector<geometry_msgs::msg::TransformStamped> & ts)
{
  auto msg = std::make_unique<tf2_msgs::msg::TFMessage>();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto & t : ts) {by_child_[t.child_frame_id] = t;}
    for (const auto & [child, t] : by_child_) {msg->transforms.push_back(t);}
  }
  pub_->publish(std::move(msg));
}

TransformListener::TransformListener(TfBuffer & buffer, Node & node)
: buffer_(buffer), logger_(node.get_logger())
{
  tf_sub_ = node.create_subscription<tf2_msgs::msg::TFMessage>("/tf", TfQoS(),
      [this](std::shared_ptr<const tf2_msgs::msg::TFMessage> m) {add(*m, false);});
  static_sub_ = node.create_subscription<tf2_msgs::msg::TFMessage>("/tf_static", TfStaticQoS(),
      [this](std::shared_ptr<const tf2_msgs::msg::TFMessage> m) {add(*m, true);});
}

void TransformListener::add(const tf2_msgs::msg::TFMessage & msg, bool is_static)
{
  for (const auto & t : msg.transforms) {
    try {
      buffer_.set_transform(t, is_static);
    } catch (const std::invalid_argument & e) {
      ++rejected_;
      MANTIS_WARN_THROTTLE(logger_, 2000, "dropped a transform from {}: {}",
        is_static ? "/tf_static" : "/tf", e.what());
    }
  }
}

}  // namespace mantis
