// Copyright 2026 Mantis developers. Apache-2.0.
// Peer for test_cli_verbs.sh: node /cli_talker publishing std_msgs/String "hello mantis" on
// /chatter (10 Hz), a 1920x1080 rgb8 sensor_msgs/Image on /camera/image at parameter `rate`
// Hz, serving /cli_talker/enable (std_srvs/srv/SetBool), echoing /cli_in to stdout, and
// writing samples of a type Mantis does not know on /mystery (raw DDS writer).
#include <chrono>
#include <iostream>
#include <memory>

#include "mantis_runtime/mantis.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "std_msgs/msg/string.hpp"
#include "std_srvs/srv/set_bool.hpp"

int main(int argc, char ** argv)
{
  auto context = mantis::init(argc, argv);
  auto node = std::make_shared<mantis::Node>("cli_talker");
  const double rate = node->declare_parameter("rate", 30.0);
  node->declare_parameter("label", std::string("camera"));
  node->declare_parameter("gain", static_cast<int64_t>(3));

  auto chatter = node->create_publisher<std_msgs::msg::String>("/chatter", 10);
  auto image_pub = node->create_publisher<sensor_msgs::msg::Image>("/camera/image",
      mantis::QoS(2));
  auto image = std::make_shared<sensor_msgs::msg::Image>();
  image->header.frame_id = "camera";
  image->width = 1920;
  image->height = 1080;
  image->encoding = "rgb8";
  image->step = 1920 * 3;
  image->data.assign(static_cast<std::size_t>(image->step) * image->height, 0x5a);
  std::shared_ptr<const sensor_msgs::msg::Image> frozen = image;

  auto service = node->create_service<std_srvs::srv::SetBool>("~/enable",
      [](const std_srvs::srv::SetBool::Request & req, std_srvs::srv::SetBool::Response & res) {
        res.success = true;
        res.message = req.data ? "enabled" : "disabled";
      });
  auto sub = node->create_subscription<std_msgs::msg::String>("/cli_in", 10,
      [](const std_msgs::msg::String & msg) {
        std::cout << "received: " << msg.data << std::endl;
      });

  mantis::QoS raw_qos(10);
  auto mystery = context->participant().create_writer("rt/mystery",
      "fake_msgs::msg::dds_::Mystery_", raw_qos);
  const std::uint8_t mystery_sample[] = {0, 1, 0, 0, 7, 0, 0, 0};

  auto slow = node->create_wall_timer(std::chrono::milliseconds(100), [&] {
        std_msgs::msg::String s;
        s.data = "hello mantis";
        chatter->publish(s);
        (void)mystery->write(mystery_sample, sizeof(mystery_sample));
      });
  auto fast = node->create_wall_timer(std::chrono::duration<double>(1.0 / rate), [&] {
        image_pub->publish(frozen);
      });
  std::cout << "ready" << std::endl;
  mantis::spin(node);
  return 0;
}
