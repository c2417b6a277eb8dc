// metadata.yaml (rosbag2_bagfile_information v9) and offered_qos_profiles YAML: emit, parse
// back, rosbag2-written text, and errors that name the field.
#include <gtest/gtest.h>

#include "mantis_bag/metadata.hpp"
#include "mantis_bag/qos_yaml.hpp"
#include "test_util.hpp"

namespace mantis_bag
{
namespace
{

BagMetadata sample_metadata()
{
  BagMetadata m;
  m.duration_ns = 5'000'000'123ULL;
  m.starting_time_ns = 1'765'000'000'000'000'000ULL;
  m.message_count = 42;
  QosProfile a;
  a.history = HistoryPolicy::kKeepAll;
  a.depth = 0;
  a.reliability = ReliabilityPolicy::kBestEffort;
  a.durability = DurabilityPolicy::kTransientLocal;
  a.deadline = QosDuration::infinite();
  a.lifespan = {3, 500};
  a.liveliness = LivelinessPolicy::kManualByTopic;
  a.liveliness_lease_duration = {1, 2};
  a.avoid_ros_namespace_conventions = true;
  m.topics_with_message_count.push_back(
    {{"/scanner/points", "sensor_msgs/msg/PointCloud2", "cdr", {a, QosProfile{}},
        "RIHS01_0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef"}, 40});
  m.topics_with_message_count.push_back({{"/tf_static", "tf2_msgs/msg/TFMessage", "cdr", {}, ""},
      2});
  m.relative_file_paths = {"run_0.mcap", "run_1.mcap"};
  m.files = {{"run_0.mcap", m.starting_time_ns, 2'000'000'000ULL, 30},
    {"run_1.mcap", m.starting_time_ns + 3'000'000'000ULL, 2'000'000'123ULL, 12}};
  m.custom_data = {{"operator", "lab A"}, {"note", "line: with colon"}};
  m.ros_distro = "jazzy";
  return m;
}

TEST(Metadata, EmitThenParseGivesTheSameStruct)
{
  BagMetadata m = sample_metadata();
  std::string yaml = metadata_to_yaml(m);
  EXPECT_NE(yaml.find("rosbag2_bagfile_information:"), std::string::npos);
  EXPECT_NE(yaml.find("version: 9"), std::string::npos);
  EXPECT_NE(yaml.find("durability: transient_local"), std::string::npos);
  EXPECT_NE(yaml.find("sec: 9223372036"), std::string::npos);
  BagMetadata back = metadata_from_yaml(yaml, "test");
  EXPECT_EQ(back, m);
}

TEST(Metadata, FileRoundTrip)
{
  auto dir = test::fresh_dir();
  BagMetadata m = sample_metadata();
  write_metadata_file(dir, m);
  EXPECT_EQ(read_metadata_file(dir), m);
  EXPECT_FALSE(std::filesystem::exists(dir / "metadata.yaml.tmp"));
}

// Text in the form rosbag2 (Jazzy, version 9) writes it.
constexpr const char * kRosbag2Text = R"(rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 2501234567
  starting_time:
    nanoseconds_since_epoch: 1712345678901234567
  message_count: 26
  topics_with_message_count:
    - topic_metadata:
        name: /chatter
        type: std_msgs/msg/String
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 7
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18
      message_count: 26
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - rosbag2_2024_04_05-12_00_00_0.mcap
  files:
    - path: rosbag2_2024_04_05-12_00_00_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1712345678901234567
      duration:
        nanoseconds: 2501234567
      message_count: 26
  custom_data: ~
  ros_distro: jazzy
)";

TEST(Metadata, ParsesRosbag2Version9Text)
{
  BagMetadata m = metadata_from_yaml(kRosbag2Text, "rosbag2.yaml");
  EXPECT_EQ(m.version, 9);
  EXPECT_EQ(m.duration_ns, 2501234567u);
  EXPECT_EQ(m.starting_time_ns, 1712345678901234567u);
  ASSERT_EQ(m.topics_with_message_count.size(), 1u);
  const auto & t = m.topics_with_message_count[0];
  EXPECT_EQ(t.message_count, 26u);
  ASSERT_EQ(t.topic_metadata.offered_qos_profiles.size(), 1u);
  const auto & q = t.topic_metadata.offered_qos_profiles[0];
  EXPECT_EQ(q.depth, 7u);
  EXPECT_EQ(q.liveliness, LivelinessPolicy::kAutomatic);
  EXPECT_EQ(q.deadline, QosDuration::infinite());
  EXPECT_EQ(m.files.size(), 1u);
  EXPECT_TRUE(m.custom_data.empty());
  EXPECT_EQ(m.ros_distro, "jazzy");
}

TEST(Metadata, ErrorsNameTheField)
{
  std::string text = kRosbag2Text;
  std::string no_count = text;
  no_count.replace(no_count.find("  message_count: 26\n  topics"), 20, "");
  try {
    metadata_from_yaml(no_count, "bag/metadata.yaml");
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("bag/metadata.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("message_count"), std::string::npos) << e.what();
  }
  std::string bad_enum = text;
  bad_enum.replace(bad_enum.find("reliability: reliable"), 21, "reliability: sometimes");
  try {
    metadata_from_yaml(bad_enum, "m.yaml");
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("offered_qos_profiles[0].reliability"), std::string::npos)
      << e.what();
    EXPECT_NE(std::string(e.what()).find("best_effort"), std::string::npos) << e.what();
  }
  EXPECT_THROW(metadata_from_yaml("[1, 2", "broken.yaml"), std::invalid_argument);
  EXPECT_THROW(metadata_from_yaml("a: 1", "other.yaml"), std::invalid_argument);
}

TEST(QosYaml, RoundTripAndOlderForms)
{
  QosProfile q;
  q.reliability = ReliabilityPolicy::kBestEffort;
  q.deadline = {0, 100};
  std::string yaml = qos_profiles_to_yaml({q, QosProfile{}});
  auto back = qos_profiles_from_yaml(yaml);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0], q);
  EXPECT_EQ(back[1], QosProfile{});
  // rosbag2 <= 8 wrote numeric policies (rmw enum values).
  auto old = qos_profiles_from_yaml(
    "- history: 1\n  depth: 3\n  reliability: 2\n  durability: 1\n"
    "  deadline: {sec: 0, nsec: 0}\n  lifespan: {sec: 0, nsec: 0}\n  liveliness: 1\n"
    "  liveliness_lease_duration: {sec: 0, nsec: 0}\n  avoid_ros_namespace_conventions: false\n");
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].reliability, ReliabilityPolicy::kBestEffort);
  EXPECT_EQ(old[0].durability, DurabilityPolicy::kTransientLocal);
  EXPECT_EQ(old[0].liveliness, LivelinessPolicy::kAutomatic);
  EXPECT_TRUE(qos_profiles_from_yaml("").empty());
  EXPECT_THROW(qos_profiles_from_yaml("- history: keep_last\n"), std::invalid_argument);
}

}  // namespace
}  // namespace mantis_bag
