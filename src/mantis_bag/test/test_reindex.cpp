// reindex after a simulated kill: the last .mcap file is cut at many offsets (inside the last
// chunk, inside its message indexes, at record boundaries); every complete chunk (and every
// complete unchunked message) must come back, with a valid summary and a fresh metadata.yaml.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "mantis_bag/bag_reader.hpp"
#include "mantis_bag/bag_writer.hpp"
#include "mantis_bag/mcap_writer.hpp"
#include "test_util.hpp"

namespace mantis_bag
{
namespace
{

using test::Expected;

struct Written
{
  std::vector<Expected> messages;   // log-time order (monotonic here)
  std::filesystem::path dir;
};

Written write_bag(const std::filesystem::path & dir, Compression c, std::uint64_t max_size)
{
  std::mt19937 rng(99);
  BagWriterOptions o;
  o.uri = dir;
  o.compression = c;
  o.chunk_size = 2048;
  o.max_bagfile_size = max_size;
  BagWriter bag;
  bag.open(o);
  TopicInfo t{"/points", "sensor_msgs/msg/PointCloud2", "cdr", {}, "RIHS01_ab", "uint8[] data",
    "ros2msg"};
  QosProfile q;
  q.reliability = ReliabilityPolicy::kBestEffort;
  q.depth = 2;
  t.offered_qos_profiles = {q};
  auto h = bag.create_topic(t);
  auto h2 = bag.create_topic({"/odom", "nav_msgs/msg/Odometry", "cdr", {QosProfile{}}, "",
      "float64 x", "ros2msg"});
  Written w;
  w.dir = dir;
  for (int i = 0; i < 120; ++i) {
    Expected e;
    e.topic = i % 5 ? "/points" : "/odom";
    e.log_time = 10'000 + static_cast<std::uint64_t>(i) * 100;
    e.publish_time = e.log_time - 1;
    e.data = test::payload(rng, 100 + rng() % 300);
    EXPECT_TRUE(bag.write(i % 5 ? h : h2, e.data, e.log_time, e.publish_time).is_ok());
    w.messages.push_back(std::move(e));
  }
  bag.close();
  return w;
}

void expect_prefix(const std::vector<Expected> & got, const std::vector<Expected> & all,
  std::size_t n, const std::string & where)
{
  ASSERT_EQ(got.size(), n) << where;
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(got[i].log_time, all[i].log_time) << where << " message " << i;
    ASSERT_EQ(got[i].topic, all[i].topic) << where << " message " << i;
    ASSERT_EQ(got[i].data, all[i].data) << where << " message " << i;
  }
}

class Reindex : public ::testing::TestWithParam<Compression> {};

TEST_P(Reindex, KeepsEveryCompleteChunkAtManyCutOffsets)
{
  auto root = test::fresh_dir();
  Written w = write_bag(root / "orig", GetParam(), 0);
  const auto file = w.dir / "orig_0.mcap";
  const auto bytes = test::read_file(file);
  McapReader orig;
  orig.open(file);
  const auto & chunks = orig.summary().chunks;
  ASSERT_GE(chunks.size(), 6u);
  // Messages whose log time is <= a chunk's end time live in that chunk or earlier ones.
  auto kept_after = [&](std::size_t complete_chunks) {
      std::size_t n = 0;
      if (complete_chunks == 0) {return n;}
      for (const auto & e : w.messages) {
        if (e.log_time <= chunks[complete_chunks - 1].end_time) {++n;}
      }
      return n;
    };
  const auto & last = chunks.back();
  std::vector<std::uint64_t> cuts;
  for (std::uint64_t d : {0, 1, 8, 9, 17, 33, 45, 60}) {cuts.push_back(last.offset + d);}
  for (int k = 1; k <= 12; ++k) {cuts.push_back(last.offset + last.length * k / 13);}
  cuts.push_back(last.offset + last.length - 1);
  cuts.push_back(last.offset + last.length);          // chunk complete, no message index
  cuts.push_back(last.offset + last.length + 5);      // inside its message index
  cuts.push_back(chunks[2].offset + 3);               // much earlier
  cuts.push_back(bytes.size() - 1);                   // only the closing magic missing
  for (std::uint64_t cut : cuts) {
    const std::string where = "cut at " + std::to_string(cut);
    auto dir = root / ("cut_" + std::to_string(cut));
    std::filesystem::create_directories(dir);
    test::write_file(dir / "cut_0.mcap", std::span<const std::byte>(bytes.data(), cut));
    // A killed writer leaves no metadata.yaml behind.
    {
      McapReader broken;
      EXPECT_THROW(broken.open(dir / "cut_0.mcap"), BagError) << where;
    }
    ReindexResult r = reindex_bag(dir);
    ASSERT_EQ(r.files.size(), 1u) << where;
    std::size_t complete = 0;
    for (const auto & c : chunks) {
      if (c.offset + c.length <= cut) {++complete;}
    }
    const std::size_t want = kept_after(complete);
    EXPECT_EQ(r.files[0].messages_kept, want) << where;
    EXPECT_EQ(r.files[0].chunks_kept, complete) << where;
    EXPECT_EQ(r.metadata.message_count, want) << where;
    BagReader reader;
    reader.open(dir);
    ASSERT_TRUE(reader.readers()[0].summary().from_summary) << where;
    EXPECT_NO_THROW(reader.readers()[0].verify()) << where;
    expect_prefix(test::read_all(reader.messages()), w.messages, want, where);
    // Complete chunks are copied byte for byte.
    const auto & new_chunks = reader.readers()[0].summary().chunks;
    ASSERT_EQ(new_chunks.size(), complete) << where;
    std::vector<std::byte> copied;
    for (std::size_t k = 0; k < complete; ++k) {
      reader.readers()[0].read_bytes(new_chunks[k].offset, new_chunks[k].length, &copied);
      ASSERT_EQ(copied, std::vector<std::byte>(bytes.begin() + static_cast<long>(chunks[k].offset),
        bytes.begin() + static_cast<long>(chunks[k].offset + chunks[k].length))) << where;
    }
    // QoS and type hash survive through the channel metadata.
    const auto & md = reader.metadata();
    ASSERT_EQ(md.topics_with_message_count.size(), 2u) << where;
    const auto & t = md.topics_with_message_count[0].topic_metadata;
    EXPECT_EQ(t.name, "/points");
    EXPECT_EQ(t.type_description_hash, "RIHS01_ab");
    ASSERT_EQ(t.offered_qos_profiles.size(), 1u);
    EXPECT_EQ(t.offered_qos_profiles[0].reliability, ReliabilityPolicy::kBestEffort);
    BagReport rep = describe_bag(dir);
    EXPECT_TRUE(rep.metadata_consistent) << where;
    for (const auto & [k, n] : rep.files[0].chunks_by_compression) {
      EXPECT_EQ(k, GetParam() == Compression::kNone ? "none" : compression_name(GetParam()));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
  Compressions, Reindex, ::testing::Values(Compression::kNone, Compression::kZstd),
  [](const ::testing::TestParamInfo<Compression> & i) {
    return i.param == Compression::kNone ? std::string("none") : std::string("zstd");
  });

TEST(ReindexBag, SplitBagWithKilledLastFile)
{
  auto root = test::fresh_dir();
  Written w = write_bag(root / "split", Compression::kLz4, 8 * 1024);
  BagMetadata before = read_metadata_file(w.dir);
  ASSERT_GE(before.files.size(), 3u);
  const auto last = w.dir / before.files.back().path;
  auto bytes = test::read_file(last);
  std::filesystem::resize_file(last, bytes.size() / 2);
  std::filesystem::remove(w.dir / "metadata.yaml");
  ReindexResult r = reindex_bag(w.dir);
  ASSERT_EQ(r.files.size(), before.files.size());
  for (std::size_t i = 0; i + 1 < r.files.size(); ++i) {
    EXPECT_TRUE(r.files[i].stop_reason.empty()) << r.files[i].stop_reason;
    EXPECT_EQ(r.files[i].messages_kept, before.files[i].message_count);
  }
  EXPECT_FALSE(r.files.back().stop_reason.empty());
  EXPECT_GT(r.files.back().bytes_dropped, 0u);
  EXPECT_LT(r.files.back().messages_kept, before.files.back().message_count);
  BagMetadata after = read_metadata_file(w.dir);
  EXPECT_EQ(after.files.size(), before.files.size());
  BagReader reader;
  reader.open(w.dir);
  auto got = test::read_all(reader.messages());
  expect_prefix(got, w.messages, after.message_count, "split");
  EXPECT_EQ(got.size(), after.message_count);
}

// --- Unchunked file written record by record (as writers with chunking off produce them).
void put_u16(std::vector<std::byte> & b, std::uint16_t v) {b.insert(b.end(), reinterpret_cast<std::byte *>(&v), reinterpret_cast<std::byte *>(&v) + 2);}
void put_u32(std::vector<std::byte> & b, std::uint32_t v) {b.insert(b.end(), reinterpret_cast<std::byte *>(&v), reinterpret_cast<std::byte *>(&v) + 4);}
void put_u64(std::vector<std::byte> & b, std::uint64_t v) {b.insert(b.end(), reinterpret_cast<std::byte *>(&v), reinterpret_cast<std::byte *>(&v) + 8);}
void put_str(std::vector<std::byte> & b, const std::string & s)
{
  put_u32(b, static_cast<std::uint32_t>(s.size()));
  b.insert(b.end(), reinterpret_cast<const std::byte *>(s.data()),
    reinterpret_cast<const std::byte *>(s.data()) + s.size());
}
void record(std::vector<std::byte> & out, std::uint8_t op, const std::vector<std::byte> & body)
{
  out.push_back(std::byte{op});
  put_u64(out, body.size());
  out.insert(out.end(), body.begin(), body.end());
}

TEST(ReindexBag, KeepsCompleteUnchunkedMessages)
{
  auto dir = test::fresh_dir() / "loose";
  std::filesystem::create_directories(dir);
  std::vector<std::byte> f(std::begin(kMcapMagic), std::end(kMcapMagic));
  std::vector<std::byte> b;
  put_str(b, "ros2");
  put_str(b, "hand-made");
  record(f, 0x01, b);
  b.clear();
  put_u16(b, 1);
  put_str(b, "std_msgs/msg/String");
  put_str(b, "ros2msg");
  put_str(b, "string data");
  record(f, 0x03, b);
  b.clear();
  put_u16(b, 0);
  put_u16(b, 1);
  put_str(b, "/loose");
  put_str(b, "cdr");
  put_u32(b, 0);
  record(f, 0x04, b);
  std::vector<std::uint64_t> ends;
  for (int i = 0; i < 10; ++i) {
    b.clear();
    put_u16(b, 0);
    put_u32(b, static_cast<std::uint32_t>(i));
    put_u64(b, 100 + static_cast<std::uint64_t>(i));
    put_u64(b, 90 + static_cast<std::uint64_t>(i));
    for (int k = 0; k < 20 + i; ++k) {b.push_back(static_cast<std::byte>(k + i));}
    record(f, 0x05, b);
    ends.push_back(f.size());
  }
  // Cut inside the 8th message: seven complete messages remain.
  test::write_file(dir / "loose_0.mcap", std::span<const std::byte>(f.data(), ends[6] + 11));
  ReindexResult r = reindex_bag(dir);
  EXPECT_EQ(r.files[0].messages_kept, 7u);
  BagReader reader;
  reader.open(dir);
  auto got = test::read_all(reader.messages());
  ASSERT_EQ(got.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(got[i].sequence, static_cast<std::uint32_t>(i));
    EXPECT_EQ(got[i].log_time, 100u + i);
    EXPECT_EQ(got[i].publish_time, 90u + i);
    EXPECT_EQ(got[i].data.size(), 20u + i);
  }
  EXPECT_EQ(reader.metadata().topics_with_message_count[0].topic_metadata.type,
    "std_msgs/msg/String");
}

TEST(ReindexBag, FileWithoutValidStartIsLeftOutAndReported)
{
  auto dir = test::fresh_dir() / "bad";
  Written w = write_bag(dir, Compression::kNone, 0);
  std::vector<std::byte> junk(5, std::byte{0x89});
  test::write_file(dir / "bad_1.mcap", junk);
  ReindexResult r = reindex_bag(dir);
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_NE(r.files[1].stop_reason.find("left out"), std::string::npos) << r.files[1].stop_reason;
  EXPECT_EQ(r.metadata.files.size(), 1u);
  EXPECT_EQ(r.metadata.message_count, w.messages.size());
}

}  // namespace
}  // namespace mantis_bag
