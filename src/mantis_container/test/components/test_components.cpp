// Copyright 2026 Mantis developers. Apache-2.0.
#include "test_components.hpp"

#include <chrono>
#include <stdexcept>

#include "mantis_container/component.hpp"

namespace mantis_container_test
{

Probe & probe()
{
  static Probe p;
  return p;
}

Talker::Talker(const mantis::NodeOptions & options)
: Node("talker", options)
{
  const int64_t size = declare_parameter<int64_t>("size", 4 * 1024 * 1024);
  const int64_t period = declare_parameter<int64_t>("period_ms", 50);
  pub_ = create_publisher<sensor_msgs::msg::Image>("image", mantis::QoS(1));
  timer_ = create_wall_timer(std::chrono::milliseconds(period), [this, size]() {
        auto img = std::make_unique<sensor_msgs::msg::Image>();
        img->encoding = "mono8";
        img->width = static_cast<uint32_t>(size);
        img->height = 1;
        img->step = img->width;
        img->data.assign(static_cast<std::size_t>(size), 7);
        probe().last_published = img.get();
        pub_->publish(std::move(img));
      });
}

Listener::Listener(const mantis::NodeOptions & options)
: Node("listener", options)
{
  ++probe().live_listeners;
  sub_ = create_subscription<sensor_msgs::msg::Image>("image", mantis::QoS(1),
      [](std::shared_ptr<const sensor_msgs::msg::Image> img) {
        probe().last_received = img.get();
        ++probe().received;
      });
}

Listener::~Listener() {--probe().live_listeners;}

Throwing::Throwing(const mantis::NodeOptions & options)
: Node("throwing", options)
{
  throw std::runtime_error("laser stage not connected on /dev/ttyUSB9");
}

BadCallback::BadCallback(const mantis::NodeOptions & options)
: Node("bad_callback", options)
{
  timer_ = create_wall_timer(std::chrono::milliseconds(20), []() {
        throw std::runtime_error("division by zero in the test callback");
      });
}

}  // namespace mantis_container_test

MANTIS_REGISTER_COMPONENT(mantis_container_test::Talker)
MANTIS_REGISTER_COMPONENT(mantis_container_test::Listener)
MANTIS_REGISTER_COMPONENT(mantis_container_test::Throwing)
MANTIS_REGISTER_COMPONENT(mantis_container_test::BadCallback)
