#include <gtest/gtest.h>

#include <stdexcept>

#include "mantis_rmw/qos.hpp"

namespace mantis::rmw {
namespace {

TEST(QosPresets, MatchRos2Profiles) {
  const auto sd = QosProfile::sensor_data();
  EXPECT_EQ(sd.reliability, Reliability::best_effort);
  EXPECT_EQ(sd.durability, Durability::volatile_);
  EXPECT_EQ(sd.history, History::keep_last);
  EXPECT_EQ(sd.depth, 5);
  const auto def = QosProfile::default_profile();
  EXPECT_EQ(def.reliability, Reliability::reliable);
  EXPECT_EQ(def.durability, Durability::volatile_);
  EXPECT_EQ(def.depth, 10);
  EXPECT_EQ(QosProfile::services().depth, 10);
  EXPECT_EQ(QosProfile::services().reliability, Reliability::reliable);
  EXPECT_EQ(QosProfile::parameters().depth, 1000);
  EXPECT_EQ(QosProfile::parameter_events().depth, 1000);
  EXPECT_EQ(QosProfile::parameter_events().reliability, Reliability::reliable);
  EXPECT_EQ(QosProfile::system_default(), def);
}

TEST(QosCompatibility, EqualProfilesAreCompatible) {
  const auto r = check_qos_compatibility(QosProfile::default_profile(), QosProfile::default_profile());
  EXPECT_TRUE(r.compatible);
  EXPECT_TRUE(r.reason.empty());
}

TEST(QosCompatibility, BestEffortOfferToReliableRequestFails) {
  const auto r = check_qos_compatibility(QosProfile::sensor_data(), QosProfile::default_profile());
  EXPECT_FALSE(r.compatible);
  EXPECT_EQ(r.reason, "reliability: offered best_effort, requested reliable");
}

TEST(QosCompatibility, ReliableOfferToBestEffortRequestIsFine) {
  EXPECT_TRUE(check_qos_compatibility(QosProfile::default_profile(), QosProfile::sensor_data()).compatible);
}

TEST(QosCompatibility, VolatileOfferToTransientLocalRequestFails) {
  QosProfile req = QosProfile::default_profile();
  req.durability = Durability::transient_local;
  const auto r = check_qos_compatibility(QosProfile::default_profile(), req);
  EXPECT_FALSE(r.compatible);
  EXPECT_NE(r.reason.find("durability"), std::string::npos);
  EXPECT_TRUE(check_qos_compatibility(req, QosProfile::default_profile()).compatible);
}

TEST(QosCompatibility, DeadlineAndLivelinessFollowRxO) {
  QosProfile off = QosProfile::default_profile();
  QosProfile req = QosProfile::default_profile();
  req.deadline = 100'000'000;
  off.deadline = 200'000'000;
  EXPECT_FALSE(check_qos_compatibility(off, req).compatible);
  off.deadline = 50'000'000;
  EXPECT_TRUE(check_qos_compatibility(off, req).compatible);

  req.liveliness = Liveliness::manual_by_topic;
  const auto r = check_qos_compatibility(off, req);
  EXPECT_FALSE(r.compatible);
  EXPECT_NE(r.reason.find("liveliness: offered automatic, requested manual_by_topic"), std::string::npos);
  off.liveliness = Liveliness::manual_by_topic;
  off.liveliness_lease_duration = 2'000'000'000;
  req.liveliness_lease_duration = 1'000'000'000;
  EXPECT_NE(check_qos_compatibility(off, req).reason.find("liveliness lease"), std::string::npos);
}

TEST(QosCompatibility, ReportsEveryFailingPolicy) {
  QosProfile req = QosProfile::default_profile();
  req.durability = Durability::transient_local;
  const auto r = check_qos_compatibility(QosProfile::sensor_data(), req);
  EXPECT_EQ(r.reason,
            "reliability: offered best_effort, requested reliable; durability: offered volatile, requested "
            "transient_local");
}

TEST(QosValidate, RejectsZeroDepthAndNonPositiveDurations) {
  QosProfile q;
  q.depth = 0;
  EXPECT_THROW(q.validate(), std::invalid_argument);
  q.history = History::keep_all;
  EXPECT_NO_THROW(q.validate());
  q.deadline = 0;
  EXPECT_THROW(q.validate(), std::invalid_argument);
}

TEST(QosToString, NamesEveryPolicy) {
  QosProfile q = QosProfile::sensor_data();
  EXPECT_EQ(to_string(q),
            "best_effort, volatile, keep_last(5), deadline=inf, lifespan=inf, liveliness=automatic(inf)");
}

}  // namespace
}  // namespace mantis::rmw
