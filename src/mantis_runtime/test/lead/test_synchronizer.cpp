// Copyright 2026 Mantis developers. Apache-2.0.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "mantis_runtime/synchronizer.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"

using sensor_msgs::msg::CameraInfo;
using sensor_msgs::msg::Image;

namespace
{

template<class M>
std::shared_ptr<const M> at(int64_t ms)
{
  auto m = std::make_shared<M>();
  m->header.stamp.sec = static_cast<int32_t>(ms / 1000);
  m->header.stamp.nanosec = static_cast<uint32_t>((ms % 1000) * 1000000);
  return m;
}

int64_t ms_of(const auto & m) {return mantis::message_stamp_ns(*m) / 1000000;}

}  // namespace

TEST(Synchronizer, ExactTimeMatchesEqualStampsOnly)
{
  mantis::ExactTimeSynchronizer<Image, CameraInfo> sync(10);
  std::vector<std::pair<int64_t, int64_t>> got;
  sync.register_callback([&](const auto & a, const auto & b) {got.emplace_back(ms_of(a), ms_of(b));});
  sync.add<0>(at<Image>(100));
  sync.add<1>(at<CameraInfo>(90));
  sync.add<1>(at<CameraInfo>(100));
  sync.add<0>(at<Image>(200));
  sync.add<1>(at<CameraInfo>(200));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], std::make_pair(int64_t{100}, int64_t{100}));
  EXPECT_EQ(got[1], std::make_pair(int64_t{200}, int64_t{200}));
  EXPECT_EQ(sync.dropped(), 1u);   // the CameraInfo at 90
}

TEST(Synchronizer, ApproximateTimePairsNearestStamps)
{
  mantis::ApproximateTimeSynchronizer<Image, Image> sync(10, std::chrono::milliseconds(20));
  std::vector<std::pair<int64_t, int64_t>> got;
  sync.register_callback([&](const auto & a, const auto & b) {got.emplace_back(ms_of(a), ms_of(b));});
  // Camera at 30 Hz-ish, depth with a few ms jitter.
  sync.add<0>(at<Image>(100));
  sync.add<1>(at<Image>(97));
  sync.add<1>(at<Image>(131));
  sync.add<0>(at<Image>(133));
  sync.add<0>(at<Image>(166));
  sync.add<1>(at<Image>(170));
  sync.add<1>(at<Image>(203));
  // (166, 170) waits: an image closer to 170 could still come, until a later one arrives.
  EXPECT_EQ(got.size(), 2u);
  sync.add<0>(at<Image>(200));
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], std::make_pair(int64_t{100}, int64_t{97}));
  EXPECT_EQ(got[1], std::make_pair(int64_t{133}, int64_t{131}));
  EXPECT_EQ(got[2], std::make_pair(int64_t{166}, int64_t{170}));
}

TEST(Synchronizer, ApproximateTimeDropsSetsWiderThanMaxInterval)
{
  mantis::ApproximateTimeSynchronizer<Image, Image, CameraInfo> sync(5, std::chrono::milliseconds(5));
  int sets = 0;
  sync.register_callback([&](const auto &, const auto &, const auto &) {++sets;});
  sync.add<0>(at<Image>(0));
  sync.add<1>(at<Image>(50));
  sync.add<2>(at<CameraInfo>(51));
  sync.add<1>(at<Image>(60));
  sync.add<0>(at<Image>(52));
  sync.add<2>(at<CameraInfo>(70));
  EXPECT_EQ(sets, 1);               // {52, 50, 51}; the image at 0 could never match
  EXPECT_GE(sync.dropped(), 1u);
  sync.add<0>(at<Image>(10));       // older than an emitted set: dropped
  EXPECT_EQ(sets, 1);
}
