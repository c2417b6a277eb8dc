// Wire compatibility with a plain Cyclone DDS application (idlc-generated
// type, Cyclone's own serialiser) on the same domain: what we take is the
// standard XCDR1 encoding, and what we write Cyclone deserialises.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include <dds/dds.h>

#include "interop_types.h"
#include "mantis_rmw/loader.hpp"
#include "test_support.hpp"

namespace mantis::rmw {
namespace {

using namespace std::chrono_literals;

constexpr const char* kType = "std_msgs::msg::dds_::String_";

// XCDR1 little-endian of struct { string data; }: header, uint32 length
// including the NUL, the characters, the NUL.
std::vector<std::uint8_t> string_cdr(const std::string& text) {
  std::vector<std::uint8_t> b = {0x00, 0x01, 0x00, 0x00};
  const auto n = static_cast<std::uint32_t>(text.size() + 1);
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(n >> (8 * i)));
  b.insert(b.end(), text.begin(), text.end());
  b.push_back(0);
  return b;
}

class Interop : public ::testing::Test {
 protected:
  void SetUp() override {
    ParticipantOptions po;
    po.localhost_only = true;
    ours_ = load_middleware("cyclonedds").create_participant(test::test_domain_id(), po);
    // Joins the domain the plugin created (same libddsc in this process).
    plain_ = dds_create_participant(test::test_domain_id(), nullptr, nullptr);
    ASSERT_GT(plain_, 0) << dds_strretcode(plain_);
    qos_ = dds_create_qos();
    dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(qos_, 1, &xcdr1);
  }
  void TearDown() override {
    dds_delete_qos(qos_);
    dds_delete(plain_);
  }
  dds_entity_t plain_topic(const std::string& name) {
    const dds_entity_t t = dds_create_topic(plain_, &std_msgs_msg_dds__String__desc, name.c_str(), nullptr, nullptr);
    EXPECT_GT(t, 0) << dds_strretcode(t);
    return t;
  }

  std::unique_ptr<Participant> ours_;
  dds_entity_t plain_ = 0;
  dds_qos_t* qos_ = nullptr;
};

TEST_F(Interop, PlainCycloneWriterSamplesArriveAsStandardXcdr1) {
  const std::string topic = test::unique_topic("interop_in");
  auto reader = ours_->create_reader(topic, kType, QosProfile::default_profile());
  const dds_entity_t w = dds_create_writer(plain_, plain_topic(topic), qos_, nullptr);
  ASSERT_GT(w, 0) << dds_strretcode(w);
  ASSERT_TRUE(test::wait_until([&] { return reader->matched_writers() == 1; }, 5s));
  char text[] = "hello mantis";
  std_msgs_msg_dds__String_ msg{text};
  ASSERT_EQ(dds_write(w, &msg), DDS_RETCODE_OK);
  SerializedSample s;
  ASSERT_TRUE(test::wait_until([&] { return reader->take(s); }, 5s));
  // 4 + 4 + 13 bytes: Cyclone pads to 24 and says so in the header options.
  auto expected = string_cdr("hello mantis");
  expected[3] = 0x03;
  expected.resize(24, 0);
  EXPECT_EQ(s.data, expected);
  dds_delete(w);
}

TEST_F(Interop, OurSamplesDeserialiseInPlainCycloneReader) {
  const std::string topic = test::unique_topic("interop_out");
  const dds_entity_t r = dds_create_reader(plain_, plain_topic(topic), qos_, nullptr);
  ASSERT_GT(r, 0) << dds_strretcode(r);
  auto writer = ours_->create_writer(topic, kType, QosProfile::default_profile());
  ASSERT_TRUE(test::wait_until([&] { return writer->matched_readers() == 1; }, 5s));
  const auto cdr = string_cdr("hello from mantis");
  ASSERT_TRUE(writer->write(cdr.data(), cdr.size()).ok());
  void* samples[1] = {nullptr};
  dds_sample_info_t info;
  int n = 0;
  ASSERT_TRUE(test::wait_until([&] { return (n = dds_take(r, samples, &info, 1, 1)) > 0; }, 5s));
  ASSERT_TRUE(info.valid_data);
  EXPECT_STREQ(static_cast<std_msgs_msg_dds__String_*>(samples[0])->data, "hello from mantis");
  dds_return_loan(r, samples, n);
  dds_delete(r);
}

}  // namespace
}  // namespace mantis::rmw
