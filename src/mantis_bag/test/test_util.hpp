#pragma once
// Shared helpers for the mantis_bag tests.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <span>
#include <random>
#include <string>
#include <vector>

#include "mantis_bag/mcap_reader.hpp"

namespace mantis_bag::test
{

/// A fresh directory under the test binary dir, named after the running test.
inline std::filesystem::path fresh_dir(const std::string & tag = "")
{
  const auto * info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "_" + info->name() + tag;
  for (char & c : name) {
    if (c == '/') {c = '_';}
  }
  auto dir = std::filesystem::path(MANTIS_TEST_BINARY_DIR) / "test_out" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct Expected
{
  std::string topic;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::vector<std::byte> data;
};

/// Seeded payload of `size` bytes that starts with the CDR header 00 01 00 00.
inline std::vector<std::byte> payload(std::mt19937 & rng, std::size_t size)
{
  std::vector<std::byte> p(size);
  for (std::size_t i = 0; i < size; ++i) {p[i] = static_cast<std::byte>(rng() & 0x3F);}
  if (size >= 4) {
    p[0] = std::byte{0};
    p[1] = std::byte{1};
    p[2] = std::byte{0};
    p[3] = std::byte{0};
  }
  return p;
}

/// Reads every message of a cursor; fails the test on an error status.
inline std::vector<Expected> read_all(MessageCursor cursor)
{
  std::vector<Expected> out;
  MessageView m;
  while (true) {
    Status st = cursor.next(&m);
    if (st.code() == Status::Code::kEndOfData) {break;}
    EXPECT_TRUE(st.is_ok()) << st.message();
    if (!st) {break;}
    out.push_back({m.channel->topic, m.sequence, m.log_time, m.publish_time,
        std::vector<std::byte>(m.data.begin(), m.data.end())});
  }
  return out;
}

inline std::vector<std::byte> read_file(const std::filesystem::path & p)
{
  std::ifstream in(p, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(c.size());
  std::memcpy(b.data(), c.data(), c.size());
  return b;
}

inline void write_file(const std::filesystem::path & p, std::span<const std::byte> bytes)
{
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char *>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace mantis_bag::test
