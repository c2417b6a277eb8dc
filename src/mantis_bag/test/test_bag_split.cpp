// BagWriter/BagReader: rosbag2 directory layout, split by size and by duration, merged
// log-time reading across files, metadata.yaml matches the files.
#include <gtest/gtest.h>

#include <random>

#include "mantis_bag/bag_reader.hpp"
#include "mantis_bag/bag_writer.hpp"
#include "test_util.hpp"

namespace mantis_bag
{
namespace
{

using test::Expected;

TopicInfo topic(const std::string & name)
{
  TopicInfo t;
  t.name = name;
  t.type = "std_msgs/msg/String";
  t.schema_text = "string data";
  QosProfile q;
  q.depth = 3;
  t.offered_qos_profiles = {q};
  t.type_description_hash = "RIHS01_00";
  return t;
}

std::vector<Expected> write_bag(
  const BagWriterOptions & options, std::size_t count, std::uint64_t step_ns, unsigned seed)
{
  std::mt19937 rng(seed);
  BagWriter bag;
  bag.open(options);
  auto a = bag.create_topic(topic("/a"));
  auto b = bag.create_topic(topic("/b"));
  std::vector<Expected> out;
  for (std::size_t i = 0; i < count; ++i) {
    Expected e;
    e.topic = i % 4 == 0 ? "/b" : "/a";
    e.log_time = 2'000'000'000ULL + i * step_ns;
    e.publish_time = e.log_time - 5;
    e.data = test::payload(rng, 900 + rng() % 200);
    EXPECT_TRUE(bag.write(i % 4 == 0 ? b : a, e.data, e.log_time, e.publish_time).is_ok());
    out.push_back(std::move(e));
  }
  bag.close();
  return out;
}

void expect_same(const std::vector<Expected> & got, const std::vector<Expected> & want)
{
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].topic, want[i].topic) << i;
    ASSERT_EQ(got[i].log_time, want[i].log_time) << i;
    ASSERT_EQ(got[i].publish_time, want[i].publish_time) << i;
    ASSERT_EQ(got[i].data, want[i].data) << i;
  }
}

TEST(BagSplit, BySizeKeepsEveryMessageAndListsEveryFile)
{
  auto dir = test::fresh_dir() / "bag";
  BagWriterOptions o;
  o.uri = dir;
  o.compression = Compression::kLz4;
  o.chunk_size = 8 * 1024;
  o.max_bagfile_size = 64 * 1024;
  auto want = write_bag(o, 400, 1'000'000, 1);
  BagMetadata md = read_metadata_file(dir);
  EXPECT_EQ(md.storage_identifier, "mcap");
  EXPECT_EQ(md.message_count, 400u);
  ASSERT_GE(md.files.size(), 4u);
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < md.files.size(); ++i) {
    EXPECT_EQ(md.files[i].path, "bag_" + std::to_string(i) + ".mcap");
    EXPECT_EQ(md.relative_file_paths[i], md.files[i].path);
    auto size = std::filesystem::file_size(dir / md.files[i].path);
    EXPECT_LT(size, o.max_bagfile_size + o.chunk_size + 4096) << md.files[i].path;
    sum += md.files[i].message_count;
    McapReader r;
    r.open(dir / md.files[i].path);
    EXPECT_EQ(r.summary().statistics.message_count, md.files[i].message_count);
    EXPECT_EQ(r.summary().channels.size(), 2u);
    auto recs = r.read_metadata("rosbag2");
    ASSERT_EQ(recs.size(), 1u);
    BagMetadata embedded = metadata_from_yaml(recs[0].at("serialized_metadata"), "record");
    EXPECT_EQ(embedded.files.size(), i + 1);
  }
  EXPECT_EQ(sum, 400u);
  EXPECT_EQ(md.starting_time_ns, want.front().log_time);
  EXPECT_EQ(md.duration_ns, want.back().log_time - want.front().log_time);
  ASSERT_EQ(md.topics_with_message_count.size(), 2u);
  EXPECT_EQ(md.topics_with_message_count[0].message_count, 300u);
  EXPECT_EQ(md.topics_with_message_count[1].message_count, 100u);
  EXPECT_EQ(md.topics_with_message_count[0].topic_metadata.offered_qos_profiles[0].depth, 3u);

  BagReader reader;
  reader.open(dir);
  EXPECT_EQ(reader.metadata(), md);
  expect_same(test::read_all(reader.messages()), want);

  BagReport rep = describe_bag(dir, true);
  EXPECT_TRUE(rep.metadata_consistent);
  EXPECT_EQ(rep.message_count, 400u);
  EXPECT_EQ(rep.files.size(), md.files.size());
  EXPECT_TRUE(rep.warnings.empty());
}

TEST(BagSplit, ByDurationStartsANewFileEachInterval)
{
  auto dir = test::fresh_dir() / "timed";
  BagWriterOptions o;
  o.uri = dir;
  o.compression = Compression::kZstd;
  o.max_bagfile_duration_ns = 1'000'000'000ULL;
  auto want = write_bag(o, 50, 100'000'000ULL, 2);   // 5 s of data, one message per 100 ms
  BagMetadata md = read_metadata_file(dir);
  ASSERT_EQ(md.files.size(), 5u);
  for (const auto & f : md.files) {
    EXPECT_EQ(f.message_count, 10u) << f.path;
    EXPECT_LT(f.duration_ns, o.max_bagfile_duration_ns) << f.path;
  }
  BagReader reader;
  reader.open(dir);
  expect_same(test::read_all(reader.messages()), want);
}

TEST(BagSplit, TopicFilterAndStartOffsetAcrossFiles)
{
  auto dir = test::fresh_dir() / "filtered";
  BagWriterOptions o;
  o.uri = dir;
  o.max_bagfile_size = 16 * 1024;
  o.chunk_size = 4096;
  auto want = write_bag(o, 200, 10'000'000ULL, 3);
  BagReader reader;
  reader.open(dir);
  ASSERT_GT(reader.files().size(), 3u);
  BagReadOptions ro;
  ro.topics = {"/b"};
  ro.start_offset_ns = 1'000'000'000ULL;   // skip the first second (100 messages)
  std::vector<Expected> filtered;
  for (const auto & e : want) {
    if (e.topic == "/b" && e.log_time >= want.front().log_time + ro.start_offset_ns) {
      filtered.push_back(e);
    }
  }
  EXPECT_EQ(filtered.size(), 25u);
  expect_same(test::read_all(reader.messages(ro)), filtered);
}

TEST(BagWriter, RejectsExistingDirectoryAndConflictingTopic)
{
  auto dir = test::fresh_dir() / "exists";
  std::filesystem::create_directories(dir);
  BagWriter bag;
  BagWriterOptions o;
  o.uri = dir;
  EXPECT_THROW(bag.open(o), std::invalid_argument);
  o.overwrite = true;
  bag.open(o);
  bag.create_topic(topic("/a"));
  TopicInfo other = topic("/a");
  other.type = "std_msgs/msg/Int32";
  EXPECT_THROW(bag.create_topic(other), std::invalid_argument);
  std::vector<std::byte> d(8);
  EXPECT_EQ(bag.write("/nope", d, 1, 1).code(), Status::Code::kInvalidArgument);
  bag.close();
  EXPECT_TRUE(std::filesystem::exists(dir / "metadata.yaml"));
}

TEST(BagReader, SingleMcapFileAndMissingMetadata)
{
  auto dir = test::fresh_dir() / "single";
  BagWriterOptions o;
  o.uri = dir;
  auto want = write_bag(o, 30, 1000, 4);
  BagReader one;
  one.open(dir / "single_0.mcap");
  EXPECT_EQ(one.metadata().message_count, 30u);
  EXPECT_EQ(one.metadata().topics_with_message_count.size(), 2u);
  expect_same(test::read_all(one.messages()), want);
  std::filesystem::remove(dir / "metadata.yaml");
  BagReader derived;
  derived.open(dir);
  EXPECT_FALSE(derived.warnings().empty());
  EXPECT_EQ(derived.metadata().message_count, 30u);
  EXPECT_EQ(derived.metadata().topics_with_message_count[0].topic_metadata.type_description_hash,
    "RIHS01_00");
}

}  // namespace
}  // namespace mantis_bag
