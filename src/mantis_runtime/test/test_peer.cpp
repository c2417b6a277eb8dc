// Helper process for test_multiprocess: node <name> in namespace <ns> that
//  - publishes std_msgs/String "tick N" on <ns>/chatter every 20 ms,
//  - echoes sensor_msgs/Image from <ns>/ping to <ns>/pong,
//  - serves std_srvs/SetBool on <ns>/toggle (success = data, message = "peer").
// Runs until SIGINT/SIGTERM.
#include <iostream>

#include "mantis_runtime/mantis.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "std_msgs/msg/string.hpp"
#include "std_srvs/srv/set_bool.hpp"

using namespace std::chrono_literals;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: mantis_runtime_test_peer NAMESPACE NAME\n";
    return 2;
  }
  auto context = mantis::init(argc, argv);
  auto node = std::make_shared<mantis::Node>(argv[2], argv[1]);
  auto chatter = node->create_publisher<std_msgs::msg::String>("chatter", 10);
  int n = 0;
  auto timer = node->create_wall_timer(20ms, [&] {
    std_msgs::msg::String m;
    m.data = "tick " + std::to_string(n++);
    chatter->publish(m);
  });
  auto pong = node->create_publisher<sensor_msgs::msg::Image>("pong", 10);
  auto ping = node->create_subscription<sensor_msgs::msg::Image>(
      "ping", 10, [&](std::unique_ptr<sensor_msgs::msg::Image> img) { pong->publish(std::move(img)); });
  auto srv = node->create_service<std_srvs::srv::SetBool>(
      "toggle", [](const std_srvs::srv::SetBool::Request& req, std_srvs::srv::SetBool::Response& res) {
        res.success = req.data;
        res.message = "peer";
      });
  mantis::spin(node);
  return 0;
}
