// Round trip McapWriter -> McapReader for each chunk compression: same bytes, same log-time
// order, same timestamps; summary fast path and scan fallback agree; filters work.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

#include "mantis_bag/mcap_reader.hpp"
#include "mantis_bag/mcap_writer.hpp"
#include "codec.hpp"
#include "test_util.hpp"

namespace mantis_bag
{
namespace
{

using test::Expected;

// Writes messages on three channels with jittered (not monotonic) log times.
std::vector<Expected> write_sample(
  const std::filesystem::path & file, Compression compression, std::uint64_t chunk_size,
  std::size_t count, unsigned seed)
{
  std::mt19937 rng(seed);
  McapWriter w;
  McapWriterOptions o;
  o.compression = compression;
  o.chunk_size = chunk_size;
  w.open(file, o);
  auto s1 = w.add_schema("std_msgs/msg/String", "ros2msg", "string data");
  auto s2 = w.add_schema("sensor_msgs/msg/Image", "ros2msg", "uint32 height\nuint8[] data");
  std::vector<std::uint16_t> ch = {
    w.add_channel(s1, "/chatter", "cdr", {{"offered_qos_profiles", ""}, {"topic_type_hash", ""}}),
    w.add_channel(s2, "/camera/image", "cdr", {}),
    w.add_channel(s1, "/rosout_like", "cdr", {})};
  const std::string topics[] = {"/chatter", "/camera/image", "/rosout_like"};
  std::vector<Expected> expected;
  for (std::size_t i = 0; i < count; ++i) {
    std::size_t c = rng() % 3;
    std::size_t size = c == 1 ? 1000 + rng() % 9000 : rng() % 300;
    if (i % 97 == 5) {size = 0;}
    Expected e;
    e.topic = topics[c];
    e.sequence = static_cast<std::uint32_t>(i);
    e.log_time = 1'000'000'000ULL + i * 1000 + (rng() % 5000);   // overlaps neighbours
    e.publish_time = e.log_time - 17;
    e.data = test::payload(rng, size);
    EXPECT_TRUE(w.write({ch[c], e.sequence, e.log_time, e.publish_time, e.data}).is_ok());
    expected.push_back(std::move(e));
  }
  w.close();
  std::stable_sort(expected.begin(), expected.end(), [](const Expected & a, const Expected & b) {
      return a.log_time < b.log_time;
    });
  return expected;
}

void expect_same(const std::vector<Expected> & got, const std::vector<Expected> & want)
{
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].log_time, want[i].log_time) << "message " << i;
    ASSERT_EQ(got[i].topic, want[i].topic) << "message " << i;
    EXPECT_EQ(got[i].publish_time, want[i].publish_time) << "message " << i;
    EXPECT_EQ(got[i].sequence, want[i].sequence) << "message " << i;
    ASSERT_EQ(got[i].data, want[i].data) << "message " << i;
  }
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, SameBytesOrderAndTimestampsThroughSummary)
{
  auto dir = test::fresh_dir();
  auto file = dir / "a.mcap";
  auto want = write_sample(file, GetParam(), 16 * 1024, 2000, 7);
  McapReader r;
  r.open(file);
  const auto & s = r.summary();
  EXPECT_TRUE(s.from_summary);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.header.profile, "ros2");
  EXPECT_EQ(s.statistics.message_count, 2000u);
  EXPECT_EQ(s.channels.size(), 3u);
  EXPECT_EQ(s.schemas.size(), 2u);
  EXPECT_GT(s.chunks.size(), 10u);
  EXPECT_NE(s.data_section_crc, 0u);
  for (const auto & c : s.chunks) {EXPECT_EQ(c.compression, compression_name(GetParam()));}
  expect_same(test::read_all(r.messages()), want);
  EXPECT_NO_THROW(r.verify());
}

TEST_P(RoundTrip, ScanFallbackReadsTheSameMessages)
{
  auto dir = test::fresh_dir();
  auto file = dir / "a.mcap";
  auto want = write_sample(file, GetParam(), 8 * 1024, 700, 11);
  // Damage one summary byte (the Statistics/Chunk Index area): the summary CRC catches it and
  // the reader falls back to a linear scan.
  auto bytes = test::read_file(file);
  McapReader good;
  good.open(file);
  std::uint64_t footer = bytes.size() - 8 - 29;
  std::uint64_t summary_start;
  std::memcpy(&summary_start, bytes.data() + footer + 9, 8);
  bytes[summary_start + 20] ^= std::byte{0x40};
  McapReader r;
  r.open_memory(bytes, "damaged-summary.mcap");
  EXPECT_FALSE(r.summary().from_summary);
  ASSERT_FALSE(r.summary().warnings.empty());
  EXPECT_NE(r.summary().warnings[0].find("CRC"), std::string::npos) << r.summary().warnings[0];
  EXPECT_EQ(r.summary().statistics.message_count, 700u);
  EXPECT_EQ(r.summary().statistics.channel_message_counts,
    good.summary().statistics.channel_message_counts);
  expect_same(test::read_all(r.messages()), want);
}

TEST_P(RoundTrip, TopicFilterAndStartTime)
{
  auto dir = test::fresh_dir();
  auto file = dir / "a.mcap";
  auto want = write_sample(file, GetParam(), 4 * 1024, 1000, 3);
  McapReader r;
  r.open(file);
  ReadOptions o;
  o.topics = {"/camera/image"};
  o.start_time = want[want.size() / 2].log_time;
  std::vector<Expected> filtered;
  for (const auto & e : want) {
    if (e.topic == "/camera/image" && e.log_time >= o.start_time) {filtered.push_back(e);}
  }
  ASSERT_FALSE(filtered.empty());
  expect_same(test::read_all(r.messages(o)), filtered);
}

TEST_P(RoundTrip, MessageLargerThanChunkSize)
{
  auto dir = test::fresh_dir();
  auto file = dir / "big.mcap";
  std::mt19937 rng(5);
  McapWriter w;
  McapWriterOptions o;
  o.compression = GetParam();
  o.chunk_size = 1024;
  w.open(file, o);
  auto c = w.add_channel(w.add_schema("std_msgs/msg/String", "ros2msg", "string data"), "/big",
      "cdr", {});
  auto big = test::payload(rng, 3 << 20);
  auto small = test::payload(rng, 10);
  ASSERT_TRUE(w.write({c, 0, 10, 9, small}).is_ok());
  ASSERT_TRUE(w.write({c, 1, 20, 19, big}).is_ok());
  ASSERT_TRUE(w.write({c, 2, 30, 29, small}).is_ok());
  w.close();
  McapReader r;
  r.open(file);
  auto got = test::read_all(r.messages());
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1].data, big);
  EXPECT_EQ(r.summary().chunks.size(), 3u);
}

INSTANTIATE_TEST_SUITE_P(
  Compressions, RoundTrip,
  ::testing::Values(Compression::kNone, Compression::kLz4, Compression::kZstd),
  [](const ::testing::TestParamInfo<Compression> & i) {
    return i.param == Compression::kNone ? std::string("none") :
    std::string(compression_name(i.param));
  });

TEST_P(RoundTrip, SharedBuffersAreWrittenWithoutChangingTheFile)
{
  // The same messages through write(copy) and write(shared owner) give byte-identical files.
  auto dir = test::fresh_dir();
  std::mt19937 rng(21);
  std::vector<std::shared_ptr<const std::vector<std::byte>>> payloads;
  for (int i = 0; i < 40; ++i) {
    std::size_t size = i % 3 == 0 ? 200 : (64 << 10) + rng() % (300 << 10);
    payloads.push_back(std::make_shared<const std::vector<std::byte>>(test::payload(rng, size)));
  }
  for (int variant = 0; variant < 2; ++variant) {
    McapWriter w;
    McapWriterOptions o;
    o.compression = GetParam();
    o.chunk_size = 1 << 20;
    w.open(dir / (std::to_string(variant) + ".mcap"), o);
    auto c = w.add_channel(w.add_schema("sensor_msgs/msg/Image", "ros2msg", "uint8[] data"),
        "/img", "cdr", {});
    for (std::size_t i = 0; i < payloads.size(); ++i) {
      MessageRecord m{c, static_cast<std::uint32_t>(i), 100 + i, 90 + i, *payloads[i]};
      Status st = variant == 0 ? w.write(m) : w.write(m, payloads[i]);
      ASSERT_TRUE(st.is_ok()) << st.message();
    }
    w.close();
  }
  EXPECT_EQ(test::read_file(dir / "0.mcap"), test::read_file(dir / "1.mcap"));
  McapReader r;
  r.open(dir / "1.mcap");
  r.verify();
  auto got = test::read_all(r.messages());
  ASSERT_EQ(got.size(), payloads.size());
  for (std::size_t i = 0; i < got.size(); ++i) {EXPECT_EQ(got[i].data, *payloads[i]) << i;}
}

TEST(Crc32, FastPathMatchesZlibForAllLengthsAndAlignments)
{
  std::mt19937 rng(8);
  std::vector<std::uint8_t> buf(70000);
  for (auto & b : buf) {b = static_cast<std::uint8_t>(rng());}
  for (std::size_t n = 0; n < 2100; ++n) {
    const std::size_t off = n % 67;
    const std::uint32_t seed = n % 5 == 0 ? 0 : static_cast<std::uint32_t>(rng());
    ASSERT_EQ(detail::crc32_update(seed, buf.data() + off, n),
      detail::crc32_reference(seed, buf.data() + off, n)) << "length " << n;
  }
  for (std::size_t n : {4095u, 4096u, 65536u, 69000u}) {
    EXPECT_EQ(detail::crc32_update(0, buf.data() + 1, n), detail::crc32_reference(0, buf.data() + 1, n));
  }
  // Known value: CRC-32 of "123456789".
  EXPECT_EQ(detail::crc32_update(0, "123456789", 9), 0xCBF43926u);
}

TEST(McapReader, EmptyFileWithoutMessagesIsValid)
{
  auto dir = test::fresh_dir();
  auto file = dir / "empty.mcap";
  {
    McapWriter w;
    w.open(file, {});
    w.close();
  }
  McapReader r;
  r.open(file);
  EXPECT_TRUE(r.summary().from_summary);
  EXPECT_EQ(r.summary().statistics.message_count, 0u);
  EXPECT_TRUE(test::read_all(r.messages()).empty());
  EXPECT_NO_THROW(r.verify());
}

TEST(McapReader, NotAnMcapFileNamesFileAndOffset)
{
  std::vector<std::byte> junk(100, std::byte{'x'});
  McapReader r;
  try {
    r.open_memory(junk, "junk.bin");
    FAIL() << "expected BagError";
  } catch (const BagError & e) {
    EXPECT_NE(std::string(e.what()).find("junk.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("offset 0"), std::string::npos) << e.what();
  }
}

TEST(McapReader, MetadataRecordsAreIndexedAndRead)
{
  auto dir = test::fresh_dir();
  auto file = dir / "m.mcap";
  {
    McapWriter w;
    w.open(file, {});
    w.add_metadata("rosbag2", {{"serialized_metadata", "a: 1\n"}});
    w.add_metadata("other", {{"k", "v"}, {"k2", ""}});
    w.close();
  }
  McapReader r;
  r.open(file);
  auto m = r.read_metadata("rosbag2");
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].at("serialized_metadata"), "a: 1\n");
  auto o = r.read_metadata("other");
  ASSERT_EQ(o.size(), 1u);
  EXPECT_EQ(o[0].size(), 2u);
}

TEST(McapWriter, RejectsBadOptionsAndUnknownChannel)
{
  McapWriterOptions o;
  o.chunk_size = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  auto dir = test::fresh_dir();
  McapWriter w;
  w.open(dir / "x.mcap", {});
  std::vector<std::byte> d(4);
  Status st = w.write({3, 0, 1, 1, d});
  EXPECT_EQ(st.code(), Status::Code::kInvalidArgument);
  EXPECT_THROW(w.add_channel(9, "/t", "cdr", {}), std::invalid_argument);
  EXPECT_EQ(parse_compression("zstd"), Compression::kZstd);
  EXPECT_THROW(parse_compression("gzip"), std::invalid_argument);
}

}  // namespace
}  // namespace mantis_bag
