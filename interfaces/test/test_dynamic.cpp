// Copyright 2026 Mantis developers. Apache-2.0.
// The by-name codec: registry lookup, decode to a tree, YAML/JSON printing, encode from a tree.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "geometry_msgs/msg/transform_stamped.hpp"
#include "mantis_interfaces/dynamic.hpp"
#include "mantis_interfaces/registry.hpp"
#include "mantis_interfaces/serialization.hpp"
#include "sensor_msgs/msg/point_cloud2.hpp"
#include "std_msgs/msg/header.hpp"

namespace mi = mantis_interfaces;

TEST(Registry, FindsTypesByEveryName)
{
  const mi::TypeInfo * a = mi::find_type("sensor_msgs/msg/Image");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(mi::find_type("sensor_msgs/Image"), a);
  EXPECT_EQ(mi::find_type("sensor_msgs::msg::dds_::Image_"), a);
  EXPECT_EQ(mi::find_type("sensor_msgs/msg/NoSuchType"), nullptr);
  EXPECT_NE(mi::find_type("composition_interfaces/srv/LoadNode_Response"), nullptr);
}

TEST(Dynamic, YamlLooksLikeRos2TopicEcho)
{
  std_msgs::msg::Header h;
  h.stamp.sec = 12;
  h.stamp.nanosec = 500;
  h.frame_id = "map";
  std::vector<uint8_t> b;
  ASSERT_TRUE(mi::serialize(h, b).ok());
  mi::DynamicValue v;
  ASSERT_TRUE(mi::decode_dynamic(*mi::find_type("std_msgs/msg/Header"), b.data(), b.size(), v).ok());
  EXPECT_EQ(mi::to_yaml(v), "stamp:\n  sec: 12\n  nanosec: 500\nframe_id: map\n");
  EXPECT_EQ(mi::to_json(v), R"({"stamp":{"sec":12,"nanosec":500},"frame_id":"map"})");
  ASSERT_NE(v.find_path("stamp.sec"), nullptr);
  EXPECT_EQ(v.find_path("stamp.sec")->as_int(), 12);
  EXPECT_EQ(v.find_path("stamp.nosuch"), nullptr);
}

TEST(Dynamic, ArraysPrintAsYamlSequencesOrLengths)
{
  sensor_msgs::msg::PointCloud2 pc;
  pc.fields.resize(2);
  pc.fields[0].name = "x";
  pc.fields[0].datatype = 7;
  pc.fields[1].name = "y";
  pc.data = {1, 2, 3};
  pc.is_dense = true;
  mi::DynamicValue v = mi::DynamicValue::make_struct();
  mi::TypeSupport<sensor_msgs::msg::PointCloud2>::to_dynamic(pc, v);
  const std::string yaml = mi::to_yaml(v);
  EXPECT_NE(yaml.find("fields:\n- name: x\n  offset: 0\n  datatype: 7\n  count: 0\n- name: y\n"),
    std::string::npos) << yaml;
  EXPECT_NE(yaml.find("data:\n- 1\n- 2\n- 3\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("is_dense: true"), std::string::npos);
  mi::YamlOptions o;
  o.no_arr = true;
  EXPECT_NE(mi::to_yaml(v, o).find("data: '<sequence length: 3>'"), std::string::npos);
  EXPECT_EQ(v.find_path("fields.1.name")->as_string(), "y");
}

TEST(Dynamic, EncodesFromStringsAndDefaults)
{
  const mi::TypeInfo & info = *mi::find_type("geometry_msgs/msg/TransformStamped");
  mi::DynamicValue in = mi::DynamicValue::make_struct();
  in.add_member("child_frame_id", mi::DynamicValue("base_link"));
  mi::DynamicValue & tr = in.add_member("transform", mi::DynamicValue::make_struct());
  mi::DynamicValue & t = tr.add_member("translation", mi::DynamicValue::make_struct());
  t.add_member("x", mi::DynamicValue("1.5"));
  t.add_member("y", mi::DynamicValue::make_int(2));
  std::vector<uint8_t> b;
  const mi::Status st = mi::encode_dynamic(info, in, b);
  ASSERT_TRUE(st.ok()) << st.message();
  geometry_msgs::msg::TransformStamped out;
  ASSERT_TRUE(mi::deserialize(b.data(), b.size(), out).ok());
  EXPECT_EQ(out.child_frame_id, "base_link");
  EXPECT_EQ(out.transform.translation.x, 1.5);
  EXPECT_EQ(out.transform.translation.y, 2.0);
  EXPECT_EQ(out.transform.rotation.w, 1.0);  // .msg default
}

TEST(Dynamic, EncodeErrorsNameTheField)
{
  const mi::TypeInfo & info = *mi::find_type("std_msgs/msg/Header");
  std::vector<uint8_t> b;
  mi::DynamicValue bad = mi::DynamicValue::make_struct();
  bad.add_member("stamp", mi::DynamicValue::make_struct()).add_member("sec",
    mi::DynamicValue("soon"));
  mi::Status st = mi::encode_dynamic(info, bad, b);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message(), "std_msgs/msg/Header: field 'stamp.sec': 'soon' is not an integer");

  mi::DynamicValue unknown = mi::DynamicValue::make_struct();
  unknown.add_member("frame", mi::DynamicValue("x"));
  st = mi::encode_dynamic(info, unknown, b);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("unknown field 'frame'"), std::string::npos);

  mi::DynamicValue range = mi::DynamicValue::make_struct();
  range.add_member("stamp", mi::DynamicValue::make_struct()).add_member("nanosec",
    mi::DynamicValue::make_int(-1));
  st = mi::encode_dynamic(info, range, b);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("negative value"), std::string::npos);
}
