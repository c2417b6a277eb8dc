#include <gtest/gtest.h>

#include <stdexcept>

#include "mantis_runtime/names.hpp"

using namespace mantis;

TEST(Names, NodeNameRules) {
  EXPECT_NO_THROW(validate_node_name("talker_1"));
  EXPECT_THROW(validate_node_name(""), std::invalid_argument);
  EXPECT_THROW(validate_node_name("1talker"), std::invalid_argument);
  try {
    validate_node_name("bad-name");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'bad-name'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'-'"), std::string::npos) << e.what();
  }
}

TEST(Names, NamespaceRules) {
  EXPECT_NO_THROW(validate_namespace("/"));
  EXPECT_NO_THROW(validate_namespace("/robot/arm"));
  EXPECT_THROW(validate_namespace("robot"), std::invalid_argument);
  EXPECT_THROW(validate_namespace("/robot/"), std::invalid_argument);
  EXPECT_THROW(validate_namespace("/a//b"), std::invalid_argument);
  EXPECT_THROW(validate_namespace("/a/9b"), std::invalid_argument);
}

TEST(Names, TopicRules) {
  EXPECT_NO_THROW(validate_topic_name("image"));
  EXPECT_NO_THROW(validate_topic_name("~/out"));
  EXPECT_NO_THROW(validate_topic_name("/{node}/x"));
  EXPECT_THROW(validate_topic_name(""), std::invalid_argument);
  EXPECT_THROW(validate_topic_name("a b"), std::invalid_argument);
  EXPECT_THROW(validate_topic_name("a/"), std::invalid_argument);
  EXPECT_THROW(validate_topic_name("~x"), std::invalid_argument);
  EXPECT_THROW(validate_topic_name("a/~"), std::invalid_argument);
  EXPECT_THROW(validate_topic_name("{node"), std::invalid_argument);
  EXPECT_THROW(validate_topic_name("1abc"), std::invalid_argument);
}

TEST(Names, Expansion) {
  EXPECT_EQ(expand_topic_name("image", "cam", "/"), "/image");
  EXPECT_EQ(expand_topic_name("image", "cam", "/robot"), "/robot/image");
  EXPECT_EQ(expand_topic_name("/abs", "cam", "/robot"), "/abs");
  EXPECT_EQ(expand_topic_name("~", "cam", "/robot"), "/robot/cam");
  EXPECT_EQ(expand_topic_name("~/out", "cam", "/robot"), "/robot/cam/out");
  EXPECT_EQ(expand_topic_name("~/out", "cam", "/"), "/cam/out");
  EXPECT_EQ(expand_topic_name("{node}/x", "cam", "/r"), "/r/cam/x");
  EXPECT_EQ(expand_topic_name("{ns}/x", "cam", "/r"), "/r/x");
  EXPECT_EQ(expand_topic_name("{ns}/x", "cam", "/"), "/x");
  EXPECT_THROW(expand_topic_name("{bogus}", "cam", "/"), std::invalid_argument);
}

TEST(Names, RemapParsing) {
  RemapRule r = parse_remap_rule("image:=/camera/image");
  EXPECT_EQ(r.kind, RemapRule::Kind::name);
  EXPECT_EQ(r.from, "image");
  EXPECT_EQ(r.to, "/camera/image");
  EXPECT_TRUE(r.node.empty());
  r = parse_remap_rule("cam:image:=raw");
  EXPECT_EQ(r.node, "cam");
  EXPECT_EQ(r.from, "image");
  r = parse_remap_rule("__ns:=robot");
  EXPECT_EQ(r.kind, RemapRule::Kind::node_namespace);
  EXPECT_EQ(r.to, "/robot");
  r = parse_remap_rule("__node:=renamed");
  EXPECT_EQ(r.kind, RemapRule::Kind::node_name);
  EXPECT_THROW(parse_remap_rule("nothing"), std::invalid_argument);
  EXPECT_THROW(parse_remap_rule("a:=b c"), std::invalid_argument);
}

TEST(Names, RemapApplication) {
  std::vector<RemapRule> rules = {parse_remap_rule("other:image:=/x"),
                                  parse_remap_rule("image:=/camera/image"),
                                  parse_remap_rule("~/out:=result")};
  EXPECT_EQ(apply_remaps("/robot/image", rules, "cam", "/robot"), "/camera/image");
  EXPECT_EQ(apply_remaps("/robot/image", rules, "other", "/robot"), "/x");
  EXPECT_EQ(apply_remaps("/robot/cam/out", rules, "cam", "/robot"), "/robot/result");
  EXPECT_EQ(apply_remaps("/unrelated", rules, "cam", "/robot"), "/unrelated");
}

TEST(Names, RosArguments) {
  RosArguments a = parse_ros_arguments({"prog", "--user", "--ros-args", "-r", "a:=b", "-p",
                                        "rate:=5.0", "--params-file", "f.yaml", "--log-level",
                                        "debug", "--", "tail"});
  EXPECT_EQ(a.unparsed, (std::vector<std::string>{"prog", "--user", "tail"}));
  ASSERT_EQ(a.remaps.size(), 1u);
  ASSERT_EQ(a.parameters.size(), 1u);
  EXPECT_EQ(a.parameters[0].first, "rate");
  EXPECT_EQ(a.parameters[0].second, "5.0");
  EXPECT_EQ(a.params_files, std::vector<std::string>{"f.yaml"});
  EXPECT_EQ(a.log_level, "debug");
  EXPECT_THROW(parse_ros_arguments({"--ros-args", "-r"}), std::invalid_argument);
  EXPECT_THROW(parse_ros_arguments({"--ros-args", "--bogus"}), std::invalid_argument);
  EXPECT_THROW(parse_ros_arguments({"--ros-args", "-p", "novalue"}), std::invalid_argument);
}

TEST(Names, DdsMapping) {
  EXPECT_EQ(to_dds_topic("/a/b"), "rt/a/b");
  EXPECT_EQ(to_dds_request_topic("/srv"), "rq/srvRequest");
  EXPECT_EQ(to_dds_reply_topic("/ns/srv"), "rr/ns/srvReply");
  EXPECT_EQ(dds_type_to_ros("sensor_msgs::msg::dds_::Image_"), "sensor_msgs/msg/Image");
  EXPECT_EQ(dds_type_to_ros("std_srvs::srv::dds_::SetBool_Request_"), "std_srvs/srv/SetBool_Request");
  EXPECT_EQ(dds_type_to_ros("NotRos"), "");
  EXPECT_EQ(ros_type_to_dds("sensor_msgs/msg/Image"), "sensor_msgs::msg::dds_::Image_");
  EXPECT_THROW(to_dds_topic("/" + std::string(300, 'a')), std::invalid_argument);
}
