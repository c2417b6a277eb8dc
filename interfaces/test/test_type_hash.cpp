// RIHS01 type hashes against the values ROS 2 Jazzy's rosidl generates for
// the same definitions (as found in rosidl_generator_c *__description.c
// outputs and `ros2 topic info -v` listings).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "mantis_interfaces/detail/all_types.hpp"
#include "mantis_interfaces/type_hash.hpp"
#include "mantis_interfaces/type_info.hpp"

using mantis_interfaces::type_hash;

TEST(TypeHash, MessagesMatchRosidl) {
  EXPECT_EQ(type_hash("std_msgs/msg/String"),
            "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18");
  EXPECT_EQ(type_hash("builtin_interfaces/msg/Time"),
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197");
  EXPECT_EQ(type_hash("geometry_msgs/msg/Point"),
            "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881");
  // Nested types (Header -> Time) and an unbounded uint8 sequence.
  EXPECT_EQ(type_hash("sensor_msgs/msg/Image"),
            "RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47");
  EXPECT_EQ(type_hash("std_msgs/msg/Header"),
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01");
}

TEST(TypeHash, ServicesAndTheirImplicitTypesMatchRosidl) {
  EXPECT_EQ(type_hash("std_srvs/srv/SetBool"),
            "RIHS01_abe9e4bb6b41b40e6789712c00ec8871923e089af3f667a79992a428cff2da0a");
  EXPECT_EQ(type_hash("std_srvs/srv/SetBool_Request"),
            "RIHS01_c62fbb99d94e1b25e8ef9e109f9581956bb1b3361a45a4e5810c36a90d29932e");
  EXPECT_EQ(type_hash("std_srvs/srv/SetBool_Response"),
            "RIHS01_d0814e7f7b4880ab77e9c57426c7aa1562ab69f11eef8e2e968812f9cbd0b059");
  // The event type refers to service_msgs/msg/ServiceEventInfo (char[16] -> uint8 array).
  EXPECT_EQ(type_hash("std_srvs/srv/SetBool_Event"),
            "RIHS01_3c4c20015afb4303eafd347b1d6a786f171a89c814726961a9593ef10df878cf");
}

TEST(TypeHash, EveryGeneratedTypeHasADistinctWellFormedHash) {
  std::set<std::string> seen;
  std::size_t count = 0;
  auto check = [&](std::string_view name) {
    const std::string_view h = type_hash(name);
    ASSERT_EQ(h.size(), 7u + 64u) << name;
    EXPECT_EQ(h.substr(0, 7), "RIHS01_") << name;
    EXPECT_EQ(h.substr(7).find_first_not_of("0123456789abcdef"), std::string_view::npos) << name;
    seen.insert(std::string(h));
    ++count;
  };
#define MANTIS_CHECK_MESSAGE(T) check(mantis_interfaces::TypeSupport<T>::info().ros_name);
  MANTIS_INTERFACES_FOR_EACH_MESSAGE(MANTIS_CHECK_MESSAGE)
#define MANTIS_CHECK_SERVICE(S) check(mantis_interfaces::ServiceSupport<S>::info().ros_name);
  MANTIS_INTERFACES_FOR_EACH_SERVICE(MANTIS_CHECK_SERVICE)
  EXPECT_GT(count, 50u);
  // Distinct definitions give distinct hashes (no two generated types here
  // are structurally identical under the same name, and names are hashed).
  EXPECT_EQ(seen.size(), count);
}

TEST(TypeHash, UnknownNameHasNone) {
  EXPECT_TRUE(type_hash("std_msgs/msg/NoSuchType").empty());
  EXPECT_TRUE(type_hash("").empty());
}
