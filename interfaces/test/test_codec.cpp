// Copyright 2026 Mantis developers. Apache-2.0.
// Byte-exact checks of the XCDR1 codec against hand-computed layouts, and its error reports.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "builtin_interfaces/msg/time.hpp"
#include "geometry_msgs/msg/point.hpp"
#include "geometry_msgs/msg/point_stamped.hpp"
#include "geometry_msgs/msg/quaternion.hpp"
#include "mantis_interfaces/serialization.hpp"
#include "mantis_interfaces/type_info.hpp"
#include "rmw_dds_common/msg/gid.hpp"
#include "rmw_dds_common/msg/node_entities_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/point_field.hpp"
#include "std_msgs/msg/empty.hpp"
#include "std_msgs/msg/string.hpp"

namespace mi = mantis_interfaces;
using Bytes = std::vector<uint8_t>;

TEST(Codec, StringLayoutHasLengthWithTerminator)
{
  std_msgs::msg::String s;
  s.data = "hi";
  Bytes b;
  ASSERT_TRUE(mi::serialize(s, b).ok());
  EXPECT_EQ(b, (Bytes{0x00, 0x01, 0x00, 0x00, 3, 0, 0, 0, 'h', 'i', 0}));
}

TEST(Codec, EmptyMessageIsOneByte)
{
  Bytes b;
  ASSERT_TRUE(mi::serialize(std_msgs::msg::Empty{}, b).ok());
  EXPECT_EQ(b, (Bytes{0x00, 0x01, 0x00, 0x00, 0x00}));
  std_msgs::msg::Empty e;
  EXPECT_TRUE(mi::deserialize(b.data(), b.size(), e).ok());
  EXPECT_TRUE(mi::type_info<std_msgs::msg::Empty>().empty);
}

TEST(Codec, AlignmentCountsFromAfterTheHeader)
{
  sensor_msgs::msg::PointField f;
  f.name = "x";
  f.offset = 4;
  f.datatype = sensor_msgs::msg::PointField::FLOAT32;
  f.count = 1;
  Bytes b;
  ASSERT_TRUE(mi::serialize(f, b).ok());
  // len(2) 'x' 0 | pad 2 | offset@8 | datatype@12 pad 3 | count@16
  EXPECT_EQ(b, (Bytes{0, 1, 0, 0, 2, 0, 0, 0, 'x', 0, 0, 0, 4, 0, 0, 0, 7, 0, 0, 0, 1, 0, 0, 0}));

  geometry_msgs::msg::PointStamped p;
  p.header.frame_id = "a";      // stamp 0..7, len 8..11, "a\0" 12..13 -> x at 16
  p.point.x = 1.0;
  ASSERT_TRUE(mi::serialize(p, b).ok());
  ASSERT_EQ(b.size(), 4u + 16u + 24u);
  double x = 0;
  std::memcpy(&x, b.data() + 4 + 16, 8);
  EXPECT_EQ(x, 1.0);
}

TEST(Codec, EmptySequenceAddsNoPadding)
{
  sensor_msgs::msg::Image img;   // header, height, width, encoding, is_bigendian, step, data
  Bytes b;
  ASSERT_TRUE(mi::serialize(img, b).ok());
  // stamp 8 + frame_id 5 (->13) pad->16 height 4 width 4 (->24) encoding 5 (->29)
  // is_bigendian 1 (->30) pad->32 step 4 (->36) data len 4 (->40)
  EXPECT_EQ(b.size(), 4u + 40u);
}

TEST(Codec, BigEndianSamplesDecode)
{
  const Bytes be{0x00, 0x00, 0x00, 0x00, 0, 0, 0, 1, 0, 0, 0, 2};
  builtin_interfaces::msg::Time t;
  ASSERT_TRUE(mi::deserialize(be.data(), be.size(), t).ok());
  EXPECT_EQ(t.sec, 1);
  EXPECT_EQ(t.nanosec, 2u);
}

TEST(Codec, UnsupportedEncapsulationIsRejected)
{
  const Bytes xcdr2{0x00, 0x07, 0x00, 0x00, 0, 0, 0, 1, 0, 0, 0, 2};
  builtin_interfaces::msg::Time t;
  const mi::Status st = mi::deserialize(xcdr2.data(), xcdr2.size(), t);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("builtin_interfaces/msg/Time: unsupported CDR encapsulation 0x0007"), std::string::npos) << st.message();
  const Bytes tiny{0x00, 0x01};
  EXPECT_NE(mi::deserialize(tiny.data(), tiny.size(), t).message().find("shorter than"),
    std::string::npos);
}

TEST(Codec, TruncationNamesFieldAndOffset)
{
  sensor_msgs::msg::Image img;
  img.header.frame_id = "camera";
  img.height = 2;
  img.width = 2;
  img.encoding = "mono8";
  img.step = 2;
  img.data = {1, 2, 3, 4};
  Bytes b;
  ASSERT_TRUE(mi::serialize(img, b).ok());
  for (std::size_t cut = 0; cut < b.size(); ++cut) {
    sensor_msgs::msg::Image out;
    const mi::Status st = mi::deserialize(b.data(), cut, out);
    ASSERT_FALSE(st.ok()) << "accepted a buffer truncated to " << cut << " bytes";
  }
  sensor_msgs::msg::Image out;
  const mi::Status st = mi::deserialize(b.data(), b.size() - 1, out);
  EXPECT_EQ(st.message(),
    "sensor_msgs/msg/Image: field 'data': needs 4 bytes, only 3 left (at byte " +
    std::to_string(b.size() - 4) + ")");
  const mi::Status st2 = mi::deserialize(b.data(), 14, out);
  EXPECT_NE(st2.message().find("field 'header.frame_id'"), std::string::npos) << st2.message();
}

TEST(Codec, HostileSequenceLengthIsRejectedWithoutAllocating)
{
  sensor_msgs::msg::Image img;
  Bytes b;
  ASSERT_TRUE(mi::serialize(img, b).ok());
  b[b.size() - 4] = 0xf0;
  b[b.size() - 3] = 0xff;
  b[b.size() - 2] = 0xff;
  b[b.size() - 1] = 0xff;
  sensor_msgs::msg::Image out;
  const mi::Status st = mi::deserialize(b.data(), b.size(), out);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("cannot fit"), std::string::npos) << st.message();
}

TEST(Codec, StringWithoutTerminatorIsRejected)
{
  Bytes b{0, 1, 0, 0, 3, 0, 0, 0, 'h', 'i', 'x'};
  std_msgs::msg::String s;
  const mi::Status st = mi::deserialize(b.data(), b.size(), s);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("not null-terminated"), std::string::npos);
}

TEST(Codec, BoundedStringsAreCheckedBothWays)
{
  rmw_dds_common::msg::NodeEntitiesInfo info;
  info.node_namespace = std::string(257, 'a');
  Bytes b;
  const mi::Status st = mi::serialize(info, b);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("bound 256"), std::string::npos) << st.message();

  info.node_namespace = std::string(256, 'a');
  ASSERT_TRUE(mi::serialize(info, b).ok());
  b[4] = 2;  // length 258 (257 chars + terminator) but only 256 chars are there
  b[5] = 1;
  rmw_dds_common::msg::NodeEntitiesInfo out;
  EXPECT_FALSE(mi::deserialize(b.data(), b.size(), out).ok());
}

TEST(Codec, DefaultsAndConstantsFollowTheDefinitions)
{
  geometry_msgs::msg::Quaternion q;
  EXPECT_EQ(q.w, 1.0);
  EXPECT_EQ(q.x, 0.0);
  EXPECT_EQ(sensor_msgs::msg::PointField::FLOAT64, 8);
  rmw_dds_common::msg::Gid gid;
  EXPECT_EQ(gid.data.size(), 16u);
  EXPECT_TRUE(mi::type_info<geometry_msgs::msg::Point>().fixed_size);
  EXPECT_TRUE(mi::type_info<rmw_dds_common::msg::Gid>().fixed_size);
  EXPECT_FALSE(mi::type_info<sensor_msgs::msg::Image>().fixed_size);
}

TEST(Codec, SchemaTextListsDependenciesAfterDelimiters)
{
  const std::string schema(mi::type_info<sensor_msgs::msg::Image>().schema);
  const std::string delim = "\n" + std::string(80, '=') + "\n";
  const auto header = schema.find(delim + "MSG: std_msgs/Header\n");
  const auto time = schema.find(delim + "MSG: builtin_interfaces/Time\n");
  ASSERT_NE(header, std::string::npos) << schema;
  ASSERT_NE(time, std::string::npos);
  EXPECT_LT(header, time);
  EXPECT_EQ(schema.find("MSG:"), schema.find("MSG: std_msgs/Header"));
  EXPECT_NE(schema.find("uint8[] data"), std::string::npos);
}

TEST(Codec, PrefixKeepsTheAlignmentStream)
{
  geometry_msgs::msg::Point p;
  p.x = 2.5;
  Bytes b;
  ASSERT_TRUE(mi::serialize(p, b, 16).ok());
  ASSERT_EQ(b.size(), 4u + 16u + 24u);
  geometry_msgs::msg::Point out;
  ASSERT_TRUE(mi::deserialize(b.data(), b.size(), out, 16).ok());
  EXPECT_EQ(out.x, 2.5);
}
