// Seeded fuzz loop: truncated, bit-flipped and overwritten variants of valid MCAP files go
// through the reader (open, summary, message iteration, verify) and the info logic. No variant
// may crash, read out of bounds (see test_mcap_fuzz_asan) or throw anything but BagError, and
// every variant must be reported: an error, or a warning in the summary/report.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "mantis_bag/bag_reader.hpp"
#include "mantis_bag/mcap_reader.hpp"
#include "mantis_bag/mcap_writer.hpp"
#include "test_util.hpp"

#ifndef MANTIS_BAG_FUZZ_ITERATIONS
#define MANTIS_BAG_FUZZ_ITERATIONS 12000
#endif

namespace mantis_bag
{
namespace
{

std::vector<std::byte> make_base(const std::filesystem::path & dir, Compression c, unsigned seed)
{
  std::mt19937 rng(seed);
  auto file = dir / ("base_" + std::to_string(static_cast<int>(c)) + ".mcap");
  {
    McapWriter w;
    McapWriterOptions o;
    o.compression = c;
    o.chunk_size = 700;
    w.open(file, o);
    auto s = w.add_schema("std_msgs/msg/String", "ros2msg", "string data");
    auto a = w.add_channel(s, "/a", "cdr", {{"offered_qos_profiles", "- history: keep_last\n"}});
    auto b = w.add_channel(s, "/b", "cdr", {});
    for (int i = 0; i < 40; ++i) {
      auto p = test::payload(rng, 10 + rng() % 120);
      EXPECT_TRUE(w.write({i % 3 ? a : b, static_cast<std::uint32_t>(i),
          1000u + static_cast<std::uint64_t>(i) * 10u, 990u + static_cast<std::uint64_t>(i), p})
        .is_ok());
    }
    w.add_metadata("rosbag2", {{"serialized_metadata", "x"}});
    w.close();
  }
  return test::read_file(file);
}

// The recovery (reindex) path over the same bytes: must keep a valid prefix or throw BagError.
void run_recovery(const std::vector<std::byte> & bytes, const std::string & name)
{
  try {
    McapReaderOptions o;
    o.recover = true;
    McapReader r;
    r.open_memory(bytes, name, o);
    EXPECT_LE(r.summary().valid_end, bytes.size());
    std::vector<std::byte> record;
    ChunkRecordInfo info;
    for (const auto & c : r.summary().chunks) {
      if (c.kind == ChunkRef::Kind::kChunk) {r.read_chunk(c, &record, &info);}
    }
    auto cur = r.messages();
    MessageView m;
    Status st;
    do {
      st = cur.next(&m);
    } while (st.is_ok());
    EXPECT_EQ(st.code(), Status::Code::kEndOfData) << name << ": " << st.message();
  } catch (const BagError & e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  } catch (const std::exception & e) {
    ADD_FAILURE() << name << ": unexpected exception type in recovery: " << e.what();
  }
}

// Returns true when the input was reported as bad; fails the test on any other exception.
bool run_reader(const std::vector<std::byte> & bytes, const std::string & name)
{
  try {
    McapReader r;
    r.open_memory(bytes, name);
    bool reported = !r.summary().warnings.empty();
    FileReport f = describe_file(r, name);
    reported = reported || !f.warnings.empty();
    auto cur = r.messages();
    MessageView m;
    std::uint64_t n = 0;
    std::uint64_t sum = 0;
    while (true) {
      Status st = cur.next(&m);
      if (st.code() == Status::Code::kEndOfData) {break;}
      if (!st) {
        EXPECT_NE(st.message().find(name), std::string::npos) << st.message();
        reported = true;
        break;
      }
      ++n;
      for (auto b : m.data) {sum += static_cast<std::uint64_t>(b);}
    }
    (void)sum;
    r.read_metadata("rosbag2");
    r.verify();
    return reported;
  } catch (const BagError & e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    return true;
  } catch (const std::exception & e) {
    ADD_FAILURE() << name << ": unexpected exception type: " << e.what();
    return true;
  }
}

TEST(McapFuzz, EveryDamagedVariantIsReportedWithoutCrashing)
{
  auto dir = test::fresh_dir();
  std::vector<std::vector<std::byte>> bases = {
    make_base(dir, Compression::kNone, 1), make_base(dir, Compression::kLz4, 2),
    make_base(dir, Compression::kZstd, 3)};
  for (std::size_t i = 0; i < bases.size(); ++i) {
    ASSERT_FALSE(run_reader(bases[i], "base" + std::to_string(i))) << "valid base reported";
  }
  std::mt19937_64 rng(20261212);
  std::size_t unreported = 0;
  std::size_t kinds[4] = {0, 0, 0, 0};
  for (int it = 0; it < MANTIS_BAG_FUZZ_ITERATIONS; ++it) {
    const auto & base = bases[rng() % bases.size()];
    std::vector<std::byte> v = base;
    const int kind = static_cast<int>(rng() % 4);
    ++kinds[kind];
    if (kind == 0) {
      v.resize(rng() % base.size());
    } else if (kind == 1) {
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) {
        v[rng() % v.size()] ^= static_cast<std::byte>(1u << (rng() % 8));
      }
    } else if (kind == 2) {
      // Hostile lengths: an 8-byte window of 0xFF or random bytes.
      std::size_t at = rng() % (v.size() - 8);
      const bool ff = rng() % 2 == 0;
      for (int k = 0; k < 8; ++k) {v[at + k] = ff ? std::byte{0xFF} : static_cast<std::byte>(rng());}
    } else {
      // Truncate and flip.
      v.resize(1 + rng() % (base.size() - 1));
      v[rng() % v.size()] ^= std::byte{0x10};
    }
    if (v == base) {continue;}
    const std::string name = "variant" + std::to_string(it) + ".mcap";
    run_recovery(v, name);
    if (!run_reader(v, name)) {
      ++unreported;
      ADD_FAILURE() << name << " (kind " << kind << ") was accepted silently";
      if (unreported > 5) {break;}
    }
  }
  EXPECT_EQ(unreported, 0u);
  EXPECT_GT(kinds[0] + kinds[1] + kinds[2] + kinds[3], 9999u);
}

TEST(McapFuzz, HostileChunkSizeIsRejectedWithoutAllocating)
{
  auto dir = test::fresh_dir();
  auto base = make_base(dir, Compression::kZstd, 4);
  McapReader good;
  good.open_memory(base, "good.mcap");
  ASSERT_FALSE(good.summary().chunks.empty());
  // Chunk layout: opcode(1) len(8) start(8) end(8) uncompressed_size(8) ...
  std::vector<std::byte> v = base;
  const std::uint64_t off = good.summary().chunks[0].offset + 1 + 8 + 8 + 8;
  const std::uint64_t huge = std::uint64_t{1} << 40;
  std::memcpy(v.data() + off, &huge, 8);
  McapReader r;
  r.open_memory(v, "hostile.mcap");  // summary still valid; the chunk is read lazily
  auto cur = r.messages();
  MessageView m;
  Status st = cur.next(&m);
  EXPECT_EQ(st.code(), Status::Code::kCorrupt);
  EXPECT_NE(st.message().find("exceeds the limit"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("hostile.mcap"), std::string::npos) << st.message();
  EXPECT_THROW(r.verify(), BagError);
}

}  // namespace
}  // namespace mantis_bag

namespace mantis_bag
{
namespace
{

TEST(McapCorruption, PayloadBitFlipIsCaughtByTheChunkCrc)
{
  auto dir = test::fresh_dir();
  auto base = make_base(dir, Compression::kNone, 6);
  McapReader good;
  good.open_memory(base, "good.mcap");
  const auto & c = good.summary().chunks[1];
  std::vector<std::byte> v = base;
  v[c.offset + c.length - 5] ^= std::byte{0x01};   // inside the last message's payload
  McapReader r;
  r.open_memory(v, "flipped.mcap");
  EXPECT_TRUE(r.summary().from_summary);   // the summary itself is intact
  auto got_status = [&](const McapReaderOptions & o) {
      McapReader x;
      x.open_memory(v, "flipped.mcap", o);
      auto cur = x.messages();
      MessageView m;
      Status st;
      do {
        st = cur.next(&m);
      } while (st.is_ok());
      return st;
    };
  Status st = got_status({});
  EXPECT_EQ(st.code(), Status::Code::kCorrupt);
  EXPECT_NE(st.message().find("chunk CRC mismatch"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("offset " + std::to_string(c.offset)), std::string::npos)
    << st.message();
  McapReaderOptions lax;
  lax.verify_crcs = false;
  EXPECT_EQ(got_status(lax).code(), Status::Code::kEndOfData);
  EXPECT_THROW(r.verify(), BagError);
}

TEST(McapCorruption, TruncatedFileNamesTheOffsetAndSuggestsReindex)
{
  auto dir = test::fresh_dir();
  auto base = make_base(dir, Compression::kLz4, 7);
  std::vector<std::byte> v(base.begin(), base.begin() + static_cast<long>(base.size() / 2));
  McapReader r;
  try {
    r.open_memory(v, "cut.mcap");
    FAIL() << "expected BagError";
  } catch (const BagError & e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cut.mcap"), std::string::npos) << what;
    EXPECT_NE(what.find("at offset"), std::string::npos) << what;
    EXPECT_NE(what.find("reindex"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace mantis_bag
