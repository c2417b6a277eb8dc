// Services and clients, parameters (overrides, validation, services), graph
// queries and /rosout within one process.
#include <gtest/gtest.h>

#include <fstream>

#include "mantis_runtime/mantis.hpp"
#include "rcl_interfaces/msg/log.hpp"
#include "rcl_interfaces/msg/parameter_event.hpp"
#include "rcl_interfaces/srv/get_parameters.hpp"
#include "rcl_interfaces/srv/list_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters.hpp"
#include "std_msgs/msg/string.hpp"
#include "std_srvs/srv/set_bool.hpp"
#include "test_support.hpp"

using namespace std::chrono_literals;
using mantis::test::unique;
using SetBool = std_srvs::srv::SetBool;

namespace {
class NodeTest : public ::testing::Test {
 protected:
  void SetUp() override { ctx_ = mantis::Context::make(); }
  mantis::NodeOptions opts() const { return mantis::NodeOptions().context(ctx_); }
  std::shared_ptr<mantis::Context> ctx_;
};
}  // namespace

TEST_F(NodeTest, ServiceRoundTripInProcess) {
  auto server = std::make_shared<mantis::Node>("server", opts());
  auto client_node = std::make_shared<mantis::Node>("client", opts());
  const std::string name = unique("toggle");
  auto srv = server->create_service<SetBool>(
      name, [](const std::shared_ptr<const SetBool::Request>& req, std::shared_ptr<SetBool::Response>& res) {
        res->success = req->data;
        res->message = req->data ? "on" : "off";
      });
  EXPECT_EQ(srv->get_service_name(), "/" + name);
  auto client = client_node->create_client<SetBool>(name);
  ASSERT_TRUE(client->wait_for_service(5s));
  mantis::MultiThreadedExecutor exec(2, ctx_);
  exec.add_node(server);
  exec.add_node(client_node);
  for (bool v : {true, false, true}) {
    SetBool::Request req;
    req.data = v;
    auto f = client->async_send_request(req);
    ASSERT_EQ(exec.spin_until_future_complete(f, 5s), mantis::FutureReturnCode::SUCCESS);
    EXPECT_EQ(f.get()->success, v);
    EXPECT_EQ(f.get()->message, v ? "on" : "off");
  }
  EXPECT_EQ(srv->requests_handled(), 3u);
  EXPECT_EQ(client->pending_requests(), 0u);
}

TEST_F(NodeTest, TwoClientsOnlySeeTheirOwnReplies) {
  auto node = std::make_shared<mantis::Node>("two_clients", opts());
  const std::string name = unique("echo");
  auto srv = node->create_service<SetBool>(
      name, [](const SetBool::Request& req, SetBool::Response& res) { res.success = req.data; });
  auto c1 = node->create_client<SetBool>(name);
  auto c2 = node->create_client<SetBool>(name);
  EXPECT_NE(c1->client_guid(), c2->client_guid());
  ASSERT_TRUE(c1->wait_for_service(5s));
  ASSERT_TRUE(c2->wait_for_service(5s));
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(node);
  SetBool::Request t, f;
  t.data = true;
  auto r1 = c1->async_send_request(t);
  auto r2 = c2->async_send_request(f);
  ASSERT_EQ(exec.spin_until_future_complete(r1, 5s), mantis::FutureReturnCode::SUCCESS);
  ASSERT_EQ(exec.spin_until_future_complete(r2, 5s), mantis::FutureReturnCode::SUCCESS);
  EXPECT_TRUE(r1.get()->success);
  EXPECT_FALSE(r2.get()->success);
}

TEST_F(NodeTest, ClientWithoutServerTimesOut) {
  auto node = std::make_shared<mantis::Node>("lonely", opts());
  auto client = node->create_client<SetBool>(unique("nobody"));
  EXPECT_FALSE(client->service_is_ready());
  EXPECT_FALSE(client->wait_for_service(100ms));
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(node);
  auto f = client->async_send_request(SetBool::Request());
  EXPECT_EQ(exec.spin_until_future_complete(f, 100ms), mantis::FutureReturnCode::TIMEOUT);
}

TEST_F(NodeTest, ParameterOverridesAndTypeErrors) {
  auto node = std::make_shared<mantis::Node>(
      "params", opts()
                    .parameter_overrides({{"rate", 25.0}, {"name", std::string("cam")}, {"count", 3}})
                    .arguments({"-p", "gain:=2"}));
  EXPECT_DOUBLE_EQ(node->declare_parameter("rate", 10.0), 25.0);
  EXPECT_EQ(node->declare_parameter("gain", 1.0), 2.0);  // YAML integer accepted for a double
  EXPECT_EQ(node->declare_parameter<std::int64_t>("other", 7), 7);
  try {
    node->declare_parameter("name", 1.5);
    FAIL() << "a string override for a double parameter must throw";
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("/params"), std::string::npos) << w;
    EXPECT_NE(w.find("'name'"), std::string::npos) << w;
    EXPECT_NE(w.find("double"), std::string::npos) << w;
    EXPECT_NE(w.find("string"), std::string::npos) << w;
  }
  mantis::ParameterDescriptor d;
  d.integer_range = mantis::IntegerRange{5, 10, 0};
  try {
    node->declare_parameter("count", mantis::ParameterValue(std::int64_t{7}), d);
    FAIL() << "an out-of-range override must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("outside"), std::string::npos) << e.what();
  }
  EXPECT_THROW(node->declare_parameter("rate", 1.0), std::invalid_argument);  // twice
  EXPECT_THROW(node->get_parameter("undeclared"), std::out_of_range);
}

TEST_F(NodeTest, SetParametersValidatesAndCallbacksCanReject) {
  auto node = std::make_shared<mantis::Node>("setter", opts());
  mantis::ParameterDescriptor d;
  d.floating_point_range = mantis::FloatingPointRange{0.0, 100.0, 0.0};
  node->declare_parameter("rate", mantis::ParameterValue(10.0), d);
  auto handle = node->add_on_set_parameters_callback([](const std::vector<mantis::Parameter>& ps) {
    for (const auto& p : ps) {
      if (p.name == "rate" && p.value.get<double>() == 13.0) return mantis::SetParametersResult{false, "unlucky"};
    }
    return mantis::SetParametersResult{};
  });
  EXPECT_TRUE(node->set_parameter({"rate", 20.0}).successful);
  EXPECT_DOUBLE_EQ(node->get_parameter("rate").value.get<double>(), 20.0);
  auto r = node->set_parameter({"rate", 13.0});
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason, "unlucky");
  EXPECT_FALSE(node->set_parameter({"rate", 500.0}).successful);
  EXPECT_FALSE(node->set_parameter({"rate", std::string("fast")}).successful);
  EXPECT_FALSE(node->set_parameter({"nope", 1.0}).successful);
  EXPECT_DOUBLE_EQ(node->get_parameter("rate").value.get<double>(), 20.0);
  node->remove_on_set_parameters_callback(handle);
  EXPECT_TRUE(node->set_parameter({"rate", 13.0}).successful);
  // atomically: all or nothing
  node->declare_parameter("a", 1);
  auto atomic = node->set_parameters_atomically({{"a", 2}, {"rate", std::string("x")}});
  EXPECT_FALSE(atomic.successful);
  EXPECT_EQ(node->get_parameter("a").value.get<std::int64_t>(), 1);
  node->declare_parameter("ns.deep.x", 1);
  auto names = node->list_parameters({"ns"}, 1);
  EXPECT_TRUE(names.empty());
  names = node->list_parameters({"ns"}, 0);
  EXPECT_EQ(names, std::vector<std::string>{"ns.deep.x"});
}

TEST_F(NodeTest, ParametersFromFile) {
  const std::string path = std::string(MANTIS_TEST_BINARY_DIR) + "/" + unique("params") + ".yaml";
  {
    std::ofstream f(path);
    f << "/**:\n  ros__parameters:\n    shared: 4\n/robot/driver:\n  ros__parameters:\n    exposure: 0.5\n";
  }
  auto node = std::make_shared<mantis::Node>(
      "driver", "/robot", opts().arguments({"--ros-args", "--params-file", path}));
  EXPECT_EQ(node->declare_parameter<std::int64_t>("shared", 1), 4);
  EXPECT_DOUBLE_EQ(node->declare_parameter("exposure", 0.1), 0.5);
  std::remove(path.c_str());
}

TEST_F(NodeTest, ParameterServicesAnswer) {
  auto node = std::make_shared<mantis::Node>("served", opts());
  node->declare_parameter("threshold", 0.25);
  auto tool = std::make_shared<mantis::Node>("tool", opts());
  auto get = tool->create_client<rcl_interfaces::srv::GetParameters>("/served/get_parameters");
  auto set = tool->create_client<rcl_interfaces::srv::SetParameters>("/served/set_parameters");
  auto list = tool->create_client<rcl_interfaces::srv::ListParameters>("/served/list_parameters");
  ASSERT_TRUE(get->wait_for_service(5s));
  ASSERT_TRUE(set->wait_for_service(5s));
  ASSERT_TRUE(list->wait_for_service(5s));
  mantis::MultiThreadedExecutor exec(2, ctx_);
  exec.add_node(node);
  exec.add_node(tool);
  rcl_interfaces::srv::SetParameters::Request sreq;
  sreq.parameters.push_back(mantis::Parameter{"threshold", 0.75}.to_msg());
  auto sf = set->async_send_request(sreq);
  ASSERT_EQ(exec.spin_until_future_complete(sf, 5s), mantis::FutureReturnCode::SUCCESS);
  ASSERT_EQ(sf.get()->results.size(), 1u);
  EXPECT_TRUE(sf.get()->results[0].successful);
  rcl_interfaces::srv::GetParameters::Request greq;
  greq.names = {"threshold"};
  auto gf = get->async_send_request(greq);
  ASSERT_EQ(exec.spin_until_future_complete(gf, 5s), mantis::FutureReturnCode::SUCCESS);
  ASSERT_EQ(gf.get()->values.size(), 1u);
  EXPECT_DOUBLE_EQ(mantis::ParameterValue::from_msg(gf.get()->values[0]).get<double>(), 0.75);
  auto lf = list->async_send_request(rcl_interfaces::srv::ListParameters::Request());
  ASSERT_EQ(exec.spin_until_future_complete(lf, 5s), mantis::FutureReturnCode::SUCCESS);
  const auto& names = lf.get()->result.names;
  EXPECT_NE(std::find(names.begin(), names.end(), "threshold"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "use_sim_time"), names.end());
}

TEST_F(NodeTest, GraphShowsNodesTopicsAndEndpointOwners) {
  auto a = std::make_shared<mantis::Node>("graph_a", "/g", opts());
  const std::string topic = unique("graph_topic");
  auto pub = a->create_publisher<std_msgs::msg::String>(topic, mantis::QoS(3).transient_local());
  auto sub = a->create_subscription<std_msgs::msg::String>(topic, 10, [](const std_msgs::msg::String&) {});
  ASSERT_TRUE(a->wait_for_graph([&] { return a->count_publishers(topic) == 1 && a->count_subscribers(topic) == 1; }, 5s));
  auto names = a->get_node_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "/g/graph_a"), names.end());
  auto topics = a->get_topic_names_and_types();
  ASSERT_EQ(topics.count("/g/" + topic), 1u);
  EXPECT_EQ(topics["/g/" + topic], std::vector<std::string>{"std_msgs/msg/String"});
  EXPECT_EQ(topics.count("ros_discovery_info"), 0u);
  auto infos = a->get_publishers_info_by_topic(topic);
  ASSERT_EQ(infos.size(), 1u);
  EXPECT_EQ(infos[0].node_name, "graph_a");
  EXPECT_EQ(infos[0].node_namespace, "/g");
  EXPECT_EQ(infos[0].gid, pub->get_gid());
  EXPECT_EQ(infos[0].qos.durability, mantis::Durability::transient_local);
  EXPECT_EQ(infos[0].qos.depth, 3);
  auto services = a->get_service_names_and_types();
  ASSERT_EQ(services.count("/g/graph_a/get_parameters"), 1u);
  EXPECT_EQ(services["/g/graph_a/get_parameters"],
            std::vector<std::string>{"rcl_interfaces/srv/GetParameters"});
}

TEST_F(NodeTest, LogRecordsReachRosout) {
  auto listener = std::make_shared<mantis::Node>("listener", opts().enable_rosout(false));
  std::vector<rcl_interfaces::msg::Log> logs;
  auto sub = listener->create_subscription<rcl_interfaces::msg::Log>(
      "/rosout", mantis::RosoutQoS(), [&](const rcl_interfaces::msg::Log& m) { logs.push_back(m); });
  auto talker = std::make_shared<mantis::Node>("talker", "/ns", opts());
  MANTIS_INFO(talker->get_logger(), "value {}", 42);
  for (int i = 0; i < 5; ++i) MANTIS_WARN_ONCE(talker->get_logger(), "once");
  MANTIS_DEBUG(talker->get_logger(), "hidden at info level");
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(listener);
  ASSERT_TRUE(mantis::test::eventually([&] {
    exec.spin_some();
    return logs.size() >= 2;
  }));
  exec.spin_some();
  ASSERT_EQ(logs.size(), 2u);
  EXPECT_EQ(logs[0].name, "ns.talker");
  EXPECT_EQ(logs[0].msg, "value 42");
  EXPECT_EQ(logs[0].level, rcl_interfaces::msg::Log::INFO);
  EXPECT_EQ(logs[1].msg, "once");
}

TEST_F(NodeTest, ParameterChangesArePublishedAsEvents) {
  auto node = std::make_shared<mantis::Node>("eventful", opts());
  node->declare_parameter("gain", 1.0);
  std::vector<rcl_interfaces::msg::ParameterEvent> events;
  auto sub = node->create_subscription<rcl_interfaces::msg::ParameterEvent>(
      "/parameter_events", mantis::ParameterEventsQoS(),
      [&](const rcl_interfaces::msg::ParameterEvent& e) {
        if (e.node == "/eventful") events.push_back(e);
      });
  ASSERT_TRUE(node->set_parameter({"gain", 2.5}).successful);
  mantis::SingleThreadedExecutor exec(ctx_);
  exec.add_node(node);
  ASSERT_TRUE(mantis::test::eventually([&] {
    exec.spin_some();
    return !events.empty();
  }));
  ASSERT_EQ(events[0].changed_parameters.size(), 1u);
  EXPECT_EQ(events[0].changed_parameters[0].name, "gain");
  EXPECT_DOUBLE_EQ(mantis::Parameter::from_msg(events[0].changed_parameters[0]).value.get<double>(), 2.5);
}
