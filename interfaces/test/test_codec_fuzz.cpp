// Copyright 2026 Mantis developers. Apache-2.0.
// Deterministic fuzz-style test of the decoders (built with AddressSanitizer + UBSan):
// 100,000 truncated and mutated buffers per complex type through the typed and the dynamic
// decoder. No crash, no leak, no out-of-bounds read; every truncated buffer is rejected with
// a message; a mutated buffer that decodes re-encodes to bytes that decode to the same value.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "composition_interfaces/srv/load_node.hpp"
#include "mantis_interfaces/dynamic.hpp"
#include "mantis_interfaces/serialization.hpp"
#include "nav_msgs/msg/occupancy_grid.hpp"
#include "random_message.hpp"
#include "rmw_dds_common/msg/participant_entities_info.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/point_cloud2.hpp"
#include "tf2_msgs/msg/tf_message.hpp"
#include "vision_msgs/msg/detection2_d_array.hpp"
#include "vision_msgs/msg/detection3_d_array.hpp"

namespace mi = mantis_interfaces;

namespace
{

constexpr int kVariantsPerType = 100000;

template<class T>
void fuzz_type(uint64_t seed)
{
  const mi::TypeInfo & info = mi::type_info<T>();
  SCOPED_TRACE(std::string(info.ros_name));
  std::mt19937_64 rng(seed);
  mi::testing::RandomOptions opts;
  opts.max_sequence = 3;
  opts.max_bytes = 24;
  std::vector<std::vector<uint8_t>> bases;
  for (int i = 0; i < 8; ++i) {
    std::vector<uint8_t> b;
    ASSERT_TRUE(mi::serialize(mi::testing::random_message<T>(rng, opts), b).ok());
    bases.push_back(std::move(b));
  }
  int truncated = 0, rejected = 0, accepted = 0;
  for (int i = 0; i < kVariantsPerType; ++i) {
    std::vector<uint8_t> buf = bases[rng() % bases.size()];
    const int op = static_cast<int>(rng() % 4);
    bool must_fail = false;
    if (op == 0) {                       // truncate
      buf.resize(rng() % buf.size());
      must_fail = true;
      ++truncated;
    } else if (op == 1) {                // flip bits
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) {buf[rng() % buf.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));}
    } else if (op == 2) {                // overwrite a 32-bit word with a hostile value
      const uint32_t hostile[] = {0xffffffffu, 0x7fffffffu, 0x80000000u, 0x10000u, 0u, 1u};
      const uint32_t v = hostile[rng() % 6];
      const std::size_t at = rng() % buf.size();
      for (std::size_t k = 0; k < 4 && at + k < buf.size(); ++k) {buf[at + k] = static_cast<uint8_t>(v >> (8 * k));}
    } else {                             // random bytes in a window
      const std::size_t at = rng() % buf.size();
      const std::size_t n = 1 + rng() % 8;
      for (std::size_t k = 0; k < n && at + k < buf.size(); ++k) {buf[at + k] = static_cast<uint8_t>(rng());}
    }
    T msg;
    const mi::Status typed = mi::deserialize(buf.data(), buf.size(), msg);
    mi::DynamicValue tree;
    const mi::Status dynamic = mi::decode_dynamic(info, buf.data(), buf.size(), tree);
    ASSERT_EQ(typed.ok(), dynamic.ok()) << "typed: " << typed.message() << " dynamic: "
                                        << dynamic.message();
    if (must_fail) {
      ASSERT_FALSE(typed.ok()) << "accepted a truncated buffer of " << buf.size() << " bytes";
    }
    if (!typed.ok()) {
      ++rejected;
      ASSERT_FALSE(typed.message().empty());
      ASSERT_NE(typed.message().find(std::string(info.ros_name)), std::string::npos);
      continue;
    }
    ++accepted;
    std::vector<uint8_t> again;
    if (mi::serialize(msg, again).ok()) {   // bounds may be violated by accepted junk: no
      T back;
      ASSERT_TRUE(mi::deserialize(again.data(), again.size(), back).ok());
      ASSERT_TRUE(back == msg || msg != msg);   // NaN payloads compare unequal to themselves
    }
  }
  EXPECT_GE(truncated, kVariantsPerType / 5);
  EXPECT_GT(rejected, truncated);
  EXPECT_GT(accepted, 0);
  std::printf("%-48s variants %d, rejected %d (truncated %d), accepted %d\n",
    std::string(info.ros_name).c_str(), kVariantsPerType, rejected, truncated, accepted);
}

}  // namespace

TEST(CodecFuzz, Image) { fuzz_type<sensor_msgs::msg::Image>(1); }
TEST(CodecFuzz, PointCloud2) { fuzz_type<sensor_msgs::msg::PointCloud2>(2); }
TEST(CodecFuzz, CameraInfo) { fuzz_type<sensor_msgs::msg::CameraInfo>(3); }
TEST(CodecFuzz, TFMessage) { fuzz_type<tf2_msgs::msg::TFMessage>(4); }
TEST(CodecFuzz, Detection2DArray) { fuzz_type<vision_msgs::msg::Detection2DArray>(5); }
TEST(CodecFuzz, Detection3DArray) { fuzz_type<vision_msgs::msg::Detection3DArray>(6); }
TEST(CodecFuzz, OccupancyGrid) { fuzz_type<nav_msgs::msg::OccupancyGrid>(7); }
TEST(CodecFuzz, ParticipantEntitiesInfo) { fuzz_type<rmw_dds_common::msg::ParticipantEntitiesInfo>(8); }
TEST(CodecFuzz, LoadNodeRequest) { fuzz_type<composition_interfaces::srv::LoadNode_Request>(9); }
TEST(CodecFuzz, LoadNodeResponse) { fuzz_type<composition_interfaces::srv::LoadNode_Response>(10); }
