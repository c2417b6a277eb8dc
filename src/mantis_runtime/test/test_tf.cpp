// Copyright 2026 Mantis developers. Apache-2.0.
// TF over topics: broadcasters and a listener in one process fill a TfBuffer; a late listener
// still gets every static transform; malformed transforms are dropped and counted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"
#include "mantis_runtime/tf.hpp"

namespace
{

geometry_msgs::msg::TransformStamped tf(const std::string & parent, const std::string & child,
  int32_t sec, double x)
{
  geometry_msgs::msg::TransformStamped t;
  t.header.frame_id = parent;
  t.header.stamp.sec = sec;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  return t;
}

template<class F>
bool spin_until(mantis::Executor & exec, F && done)
{
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done() && std::chrono::steady_clock::now() < end) {
    exec.spin_some(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

}  // namespace

TEST(Tf, BroadcastersFeedListenersIncludingLateStaticJoiners)
{
  ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  ::setenv("ROS_DOMAIN_ID", std::to_string(30 + ::getpid() % 150).c_str(), 1);
  auto talker = std::make_shared<mantis::Node>("tf_talker");
  auto ear = std::make_shared<mantis::Node>("tf_ear");
  mantis::SingleThreadedExecutor exec;
  exec.add_node(talker);
  exec.add_node(ear);
  mantis::TransformBroadcaster dynamic(*talker);
  mantis::StaticTransformBroadcaster statics(*talker);
  statics.send(tf("base_link", "camera_link", 0, 0.1));
  statics.send(tf("camera_link", "camera_optical_frame", 0, 0.02));

  mantis::TfBuffer buffer;
  mantis::TransformListener listener(buffer, *ear);
  dynamic.send(tf("odom", "base_link", 1, 1.0));
  dynamic.send(tf("odom", "base_link", 2, 2.0));
  ASSERT_TRUE(spin_until(exec, [&] {return buffer.can_transform("odom", "camera_optical_frame",
    1500000000LL);}));
  EXPECT_NEAR(buffer.lookup("odom", "camera_optical_frame", 1500000000LL).translation().x(),
    1.5 + 0.12, 1e-9);

  // A listener created after the statics were sent still receives both (transient local).
  auto late = std::make_shared<mantis::Node>("tf_late");
  exec.add_node(late);
  mantis::TfBuffer late_buffer;
  mantis::TransformListener late_listener(late_buffer, *late);
  ASSERT_TRUE(spin_until(exec, [&] {return late_buffer.can_transform("base_link",
    "camera_optical_frame");}));

  auto bad = tf("", "nowhere", 3, 0.0);
  dynamic.send(bad);
  ASSERT_TRUE(spin_until(exec, [&] {return listener.rejected() == 1;}));
  exec.remove_node(late);
  exec.remove_node(ear);
  exec.remove_node(talker);
}
