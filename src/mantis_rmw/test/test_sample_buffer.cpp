// The sample-buffer allocator of the Cyclone DDS plugin: sizes, alignment,
// reuse of freed large buffers and the cache's bounds.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "sample_buffer.hpp"

namespace mantis::rmw::cyclone {
namespace {

class SampleBufferTest : public ::testing::Test {
 protected:
  void SetUp() override { clear_sample_buffer_cache(); }
  void TearDown() override { clear_sample_buffer_cache(); }
};

TEST_F(SampleBufferTest, SmallBuffersAreHeapAllocatedAndNotCached) {
  SampleBuffer b = allocate_sample_buffer(1000);
  ASSERT_NE(b.get(), nullptr);
  EXPECT_EQ(b.get_deleter().mapped, 0u);
  std::memset(b.get(), 0x11, 1000);
  b.reset();
  EXPECT_EQ(sample_buffer_cache_state().entries, 0u);
}

TEST_F(SampleBufferTest, LargeBufferIsHugePageAlignedAndHoldsItsBytes) {
  const std::size_t size = 8 * 1024 * 1024 + 4;
  SampleBuffer b = allocate_sample_buffer(size);
  ASSERT_NE(b.get(), nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.get()) % kLargeSampleGranule, 0u);
  EXPECT_EQ(b.get_deleter().mapped, 10u * 1024 * 1024);  // rounded up to 2 MiB granules
  for (std::size_t i = 0; i < size; ++i) b[i] = static_cast<std::uint8_t>(i * 7);
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < size; ++i) sum += b[i];
  std::uint64_t expected = 0;
  for (std::size_t i = 0; i < size; ++i) expected += static_cast<std::uint8_t>(i * 7);
  EXPECT_EQ(sum, expected);
}

TEST_F(SampleBufferTest, FreedLargeBufferIsReusedForTheSameSizeClass) {
  std::uint8_t* first = nullptr;
  {
    SampleBuffer b = allocate_sample_buffer(3 * 1024 * 1024);
    first = b.get();
  }
  EXPECT_EQ(sample_buffer_cache_state().entries, 1u);
  EXPECT_EQ(sample_buffer_cache_state().bytes, 4u * 1024 * 1024);
  // Another size class does not take it...
  SampleBuffer other = allocate_sample_buffer(5 * 1024 * 1024);
  EXPECT_NE(other.get(), first);
  EXPECT_EQ(sample_buffer_cache_state().entries, 1u);
  // ...the same class (3.5 MiB also rounds to 4 MiB) does.
  SampleBuffer again = allocate_sample_buffer(3 * 1024 * 1024 + 512 * 1024);
  EXPECT_EQ(again.get(), first);
  EXPECT_EQ(sample_buffer_cache_state().entries, 0u);
}

TEST_F(SampleBufferTest, CacheStaysWithinItsEntryAndByteBounds) {
  std::vector<SampleBuffer> held;
  for (std::size_t i = 0; i < kSampleBufferCacheEntries + 4; ++i) {
    held.push_back(allocate_sample_buffer(kLargeSampleBuffer));
    ASSERT_NE(held.back().get(), nullptr);
  }
  held.clear();
  EXPECT_EQ(sample_buffer_cache_state().entries, kSampleBufferCacheEntries);
  EXPECT_LE(sample_buffer_cache_state().bytes, kSampleBufferCacheBytes);

  std::vector<SampleBuffer> big;
  for (int i = 0; i < 8; ++i) big.push_back(allocate_sample_buffer(30u * 1024 * 1024));
  big.clear();
  const SampleBufferCacheState s = sample_buffer_cache_state();
  EXPECT_LE(s.bytes, kSampleBufferCacheBytes);
  EXPECT_EQ(s.entries, kSampleBufferCacheBytes / (30u * 1024 * 1024));
}

TEST_F(SampleBufferTest, AbsurdSizeGivesNullInsteadOfThrowing) {
  SampleBuffer b = allocate_sample_buffer(SIZE_MAX - 16);
  EXPECT_EQ(b.get(), nullptr);
}

}  // namespace
}  // namespace mantis::rmw::cyclone
