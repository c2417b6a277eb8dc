// Endpoints announce their type hash in USER_DATA as ROS 2 Jazzy does
// ("typehash=RIHS01_<hex>;"), seen by another participant through discovery.
#include <gtest/gtest.h>

#include "mantis_rmw/middleware.hpp"
#include "mantis_runtime/mantis.hpp"
#include "std_msgs/msg/string.hpp"
#include "std_srvs/srv/set_bool.hpp"
#include "test_support.hpp"

using namespace std::chrono_literals;

namespace {

constexpr const char* kStringHash = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18";
constexpr const char* kSetBoolHash = "RIHS01_abe9e4bb6b41b40e6789712c00ec8871923e089af3f667a79992a428cff2da0a";

// USER_DATA of the remote endpoint of `kind` on `dds_topic` seen by `observer`, or
// nullopt while it is not discovered.
std::optional<std::string> remote_user_data(mantis::Context& observer, mantis::rmw::EntityKind kind,
                                            const std::string& dds_topic) {
  for (const auto& ev : observer.participant().graph_snapshot()) {
    if (ev.kind == kind && !ev.own && ev.topic == dds_topic) return ev.user_data;
  }
  return std::nullopt;
}

}  // namespace

TEST(TypeHashUserData, TopicAndServiceEndpointsCarryTheJazzyHash) {
  (void)mantis::test::test_domain();
  auto ctx = mantis::Context::make();
  auto observer = mantis::Context::make();
  auto node = std::make_shared<mantis::Node>("hashed", mantis::NodeOptions().context(ctx));
  const std::string topic = "/" + mantis::test::unique("hashed_chatter");
  const std::string service = "/" + mantis::test::unique("hashed_toggle");
  mantis::PublisherOptions po;
  po.user_data = "extra=1;";
  auto pub = node->create_publisher<std_msgs::msg::String>(topic, 10, po);
  auto sub = node->create_subscription<std_msgs::msg::String>(topic, 10, [](const std_msgs::msg::String&) {});
  auto srv = node->create_service<std_srvs::srv::SetBool>(
      service, [](const std_srvs::srv::SetBool::Request&, std_srvs::srv::SetBool::Response&) {});
  auto cli = node->create_client<std_srvs::srv::SetBool>(service);

  using mantis::rmw::EntityKind;
  const std::string expected_topic = std::string("typehash=") + kStringHash + ";";
  const std::string expected_service = std::string("typehash=") + kSetBoolHash + ";";
  struct Case {
    EntityKind kind;
    std::string dds_topic;
    std::string user_data;
  };
  const std::vector<Case> cases = {
      {EntityKind::writer, mantis::to_dds_topic(topic), expected_topic + "extra=1;"},
      {EntityKind::reader, mantis::to_dds_topic(topic), expected_topic},
      {EntityKind::reader, mantis::to_dds_request_topic(service), expected_service},
      {EntityKind::writer, mantis::to_dds_reply_topic(service), expected_service},
      {EntityKind::writer, mantis::to_dds_request_topic(service), expected_service},
      {EntityKind::reader, mantis::to_dds_reply_topic(service), expected_service},
  };
  for (const auto& c : cases) {
    std::optional<std::string> ud;
    ASSERT_TRUE(mantis::test::eventually([&] { return (ud = remote_user_data(*observer, c.kind, c.dds_topic)).has_value(); }))
        << mantis::rmw::to_string(c.kind) << " on " << c.dds_topic << " not discovered";
    EXPECT_EQ(*ud, c.user_data) << mantis::rmw::to_string(c.kind) << " on " << c.dds_topic;
  }
}
