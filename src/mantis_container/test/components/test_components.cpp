// Copyright 2026 Mantis developers. Apache-2.0.
#include "test_components.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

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
      [this](std::shared_ptr<const sensor_msgs::msg::Image> img) {
        probe().last_received = img.get();
        const int n = ++probe().received;
        // The launch tests read these lines: composed with the talker, the image is the object
        // the talker published; from another process it is a copy decoded from DDS.
        const bool same = img.get() == probe().last_published.load();
        const bool intact = img->data.size() == static_cast<std::size_t>(img->width) * img->height &&
          !img->data.empty() && img->data.front() == 7 && img->data.back() == 7;
        if (n <= 3) {
          MANTIS_INFO(get_logger(), "image {}: {} bytes, {}, {}", n, img->data.size(),
            same ? "same object as published (zero-copy)" : "a copy received over DDS",
            intact ? "content intact" : "content CORRUPT");
        }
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

Blocker::Blocker(const mantis::NodeOptions & options)
: Node("blocker", options)
{
  timer_ = create_wall_timer(std::chrono::milliseconds(10), []() {
        probe().blocked = true;
        while (!probe().release.load()) {
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        probe().blocked = false;
      });
}

}  // namespace mantis_container_test

MANTIS_REGISTER_COMPONENT(mantis_container_test::Talker)
MANTIS_REGISTER_COMPONENT(mantis_container_test::Listener)
MANTIS_REGISTER_COMPONENT(mantis_container_test::Throwing)
MANTIS_REGISTER_COMPONENT(mantis_container_test::BadCallback)
MANTIS_REGISTER_COMPONENT(mantis_container_test::Blocker)
