// Copyright 2026 Mantis developers. Apache-2.0.
// The verbs' YAML -> DynamicValue path (what `topic pub` and `service call` send), option
// parsing and name helpers.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.hpp"

namespace mi = mantis_interfaces;

TEST(YamlToDynamic, NestedMapsAndSequencesEncodeForTheFieldTypes)
{
  const mi::TypeInfo * image = mi::find_type("sensor_msgs/msg/Image");
  ASSERT_NE(image, nullptr);
  const auto v = mantis_cli::yaml_to_dynamic(
    "{header: {frame_id: cam, stamp: {sec: 12}}, width: 4, height: 1, encoding: mono8, "
    "data: [1, 2, 250, 7]}", "values");
  std::vector<uint8_t> bytes;
  const auto st = mi::encode_dynamic(*image, v, bytes);
  ASSERT_TRUE(st.ok()) << st.message();
  mi::DynamicValue back;
  ASSERT_TRUE(mi::decode_dynamic(*image, bytes.data(), bytes.size(), back).ok());
  ASSERT_NE(back.find_path("header.frame_id"), nullptr);
  EXPECT_EQ(back.find_path("header.frame_id")->as_string(), "cam");
  EXPECT_EQ(back.find_path("header.stamp.sec")->as_int(), 12);
  EXPECT_EQ(back.find_path("width")->as_uint(), 4u);
  EXPECT_EQ(back.find_path("step")->as_uint(), 0u);  // missing member: default
  const auto & data = back.find_path("data")->as_bytes();
  EXPECT_EQ(data, (std::vector<uint8_t>{1, 2, 250, 7}));
}

TEST(YamlToDynamic, EmptyTextIsAnEmptyStruct)
{
  const auto v = mantis_cli::yaml_to_dynamic("", "values");
  ASSERT_TRUE(v.is_struct());
  EXPECT_TRUE(v.as_struct().empty());
}

TEST(YamlToDynamic, ValueOutOfRangeIsAnErrorNamingTheField)
{
  const mi::TypeInfo * image = mi::find_type("sensor_msgs/msg/Image");
  ASSERT_NE(image, nullptr);
  std::vector<uint8_t> bytes;
  const auto st = mi::encode_dynamic(*image, mantis_cli::yaml_to_dynamic("{data: [300]}", "v"),
      bytes);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("data"), std::string::npos) << st.message();
}

TEST(YamlToDynamic, MalformedOrNonMapYamlThrowsNamingTheInput)
{
  try {
    mantis_cli::yaml_to_dynamic("{data: [1, 2", "request values");
    FAIL() << "no exception";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("request values: not valid YAML"), std::string::npos)
      << e.what();
  }
  try {
    mantis_cli::yaml_to_dynamic("[1, 2]", "values");
    FAIL() << "no exception";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("values: expected a YAML map"), std::string::npos)
      << e.what();
  }
}

TEST(Options, QosWordsAndNodeNames)
{
  EXPECT_EQ(mantis_cli::parse_reliability("best_effort"), mantis::Reliability::best_effort);
  EXPECT_EQ(mantis_cli::parse_reliability("reliable"), mantis::Reliability::reliable);
  EXPECT_EQ(mantis_cli::parse_durability("transient_local"), mantis::Durability::transient_local);
  EXPECT_THROW(mantis_cli::parse_reliability("sometimes"), std::invalid_argument);
  EXPECT_THROW(mantis_cli::parse_durability("forever"), std::invalid_argument);
  EXPECT_EQ(mantis_cli::node_fqn("talker"), "/talker");
  EXPECT_EQ(mantis_cli::node_fqn("/ns/talker"), "/ns/talker");
}
