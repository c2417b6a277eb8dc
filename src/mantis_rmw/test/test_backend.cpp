// Behaviour of one middleware plugin inside one process (two participants on
// one domain, loopback only). Built once per backend: MANTIS_RMW_TEST_BACKEND
// names it ("cyclonedds" -> test_cyclonedds, "fastdds" -> test_fastdds),
// since a process can load only one middleware.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <optional>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "mantis_rmw/loader.hpp"
#include "test_support.hpp"

namespace mantis::rmw {
namespace {

using namespace std::chrono_literals;
using test::make_payload;
using test::unique_topic;
using test::wait_until;

constexpr const char* kType = "mantis_msgs::msg::dds_::Blob_";

class BackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Middleware& mw = load_middleware(MANTIS_RMW_TEST_BACKEND);
    ParticipantOptions options;
    options.localhost_only = true;
    a_ = mw.create_participant(test::test_domain_id(), options);
    b_ = mw.create_participant(test::test_domain_id(), options);
  }

  static bool take_one(Reader& r, SerializedSample& s, std::chrono::milliseconds timeout = 5s) {
    return wait_until([&] { return r.take(s); }, timeout);
  }

  std::unique_ptr<Participant> a_;
  std::unique_ptr<Participant> b_;
};

TEST_F(BackendTest, SmallSampleArrivesByteIdenticalWithMetadata) {
  const std::string topic = unique_topic("small");
  auto reader = b_->create_reader(topic, kType, QosProfile::default_profile());
  auto writer = a_->create_writer(topic, kType, QosProfile::default_profile());
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 1; }, 5s));

  // 13 bytes: not a multiple of 4, so padding must not leak into the sample.
  const auto payload = make_payload(13, 1);
  const std::int64_t stamp = 1'700'000'000'123'456'789;
  ASSERT_TRUE(writer->write(payload.data(), payload.size(), stamp).ok());

  SerializedSample s;
  ASSERT_TRUE(take_one(*reader, s));
  // Same bytes plus 3 zero bytes of padding, counted in the header options.
  auto expected = payload;
  expected[3] = 0x03;
  expected.resize(16, 0);
  EXPECT_EQ(s.data, expected);
  EXPECT_EQ(s.data, test::as_transmitted(payload));
  EXPECT_EQ(s.info.source_timestamp_ns, stamp);
  EXPECT_EQ(s.info.publication_gid, writer->gid());
  EXPECT_GT(s.info.reception_timestamp_ns, 0);
  EXPECT_FALSE(reader->take(s));
}

TEST_F(BackendTest, EightMegabyteSampleArrivesByteIdentical) {
  const std::string topic = unique_topic("large");
  auto reader = b_->create_reader(topic, kType, QosProfile::default_profile());
  auto writer = a_->create_writer(topic, kType, QosProfile::default_profile());
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 1; }, 5s));
  const auto payload = make_payload(8 * 1024 * 1024, 2);
  ASSERT_TRUE(writer->write(payload.data(), payload.size()).ok());
  SerializedSample s;
  ASSERT_TRUE(take_one(*reader, s, 10s));
  ASSERT_EQ(s.data.size(), payload.size());
  EXPECT_TRUE(s.data == payload);
}

// Successive large samples of a few sizes, written in place and taken in
// place while older ones may still be held for retransmission: the plugin
// reuses freed large buffers (Cyclone plugin), so every sample must arrive
// with its own bytes, never a previous sample's, across participants and to
// a reader in the writer's own participant.
TEST_F(BackendTest, SuccessiveLargeSamplesArriveWithTheirOwnBytes) {
  const std::string topic = unique_topic("large_reuse");
  QosProfile qos = QosProfile::default_profile();
  qos.depth = 2;
  auto remote = b_->create_reader(topic, kType, qos);
  auto local = a_->create_reader(topic, kType, qos);
  auto writer = a_->create_writer(topic, kType, qos);
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 2; }, 5s));
  const std::size_t sizes[] = {8 * 1024 * 1024, 3 * 1024 * 1024 + 2, 8 * 1024 * 1024, 1024 * 1024,
                               8 * 1024 * 1024 - 3, 3 * 1024 * 1024 + 2};
  int i = 0;
  for (const std::size_t size : sizes) {
    SCOPED_TRACE(size);
    const auto payload = make_payload(size, static_cast<std::uint8_t>(40 + i++));
    ASSERT_TRUE(writer
                    ->write_in_place(size,
                                     [&](std::uint8_t* dst) {
                                       std::copy(payload.begin(), payload.end(), dst);
                                       return Status::success();
                                     })
                    .ok());
    for (Reader* r : {remote.get(), local.get()}) {
      bool same = false;
      std::size_t got_size = 0;
      ASSERT_TRUE(wait_until(
          [&] {
            return r->take_in_place([&](const std::uint8_t* data, std::size_t n, const SampleInfo&) {
              got_size = n;
              const auto expected = test::as_transmitted(payload);
              same = n == expected.size() && std::equal(expected.begin(), expected.end(), data);
            });
          },
          20s));
      EXPECT_EQ(got_size, test::as_transmitted(payload).size());
      EXPECT_TRUE(same);
    }
  }
}

// write_in_place/take_in_place carry the same bytes and metadata as
// write/take, padding included, across participants and to a reader in the
// writer's own participant; a failing fill publishes nothing.
TEST_F(BackendTest, InPlaceWriteAndTakeCarryTheSameBytesAsCopyingOnes) {
  const std::string topic = unique_topic("in_place");
  auto remote = b_->create_reader(topic, kType, QosProfile::default_profile());
  auto local = a_->create_reader(topic, kType, QosProfile::default_profile());
  auto writer = a_->create_writer(topic, kType, QosProfile::default_profile());
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 2; }, 5s));

  for (const std::size_t size : {std::size_t{13}, std::size_t{4096}, std::size_t{300 * 1024}}) {
    SCOPED_TRACE(size);
    const auto payload = make_payload(size, static_cast<std::uint8_t>(size % 251));
    const std::int64_t stamp = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(size);
    std::size_t asked = 0;
    ASSERT_TRUE(writer
                    ->write_in_place(
                        size,
                        [&](std::uint8_t* dst) {
                          asked = size;
                          std::copy(payload.begin(), payload.end(), dst);
                          return Status::success();
                        },
                        stamp)
                    .ok());
    EXPECT_EQ(asked, size);
    for (Reader* r : {remote.get(), local.get()}) {
      std::vector<std::uint8_t> got;
      SampleInfo info;
      ASSERT_TRUE(wait_until(
          [&] {
            return r->take_in_place([&](const std::uint8_t* data, std::size_t n, const SampleInfo& i) {
              got.assign(data, data + n);
              info = i;
            });
          },
          10s));
      EXPECT_EQ(got, test::as_transmitted(payload));
      EXPECT_EQ(info.source_timestamp_ns, stamp);
      EXPECT_EQ(info.publication_gid, writer->gid());
      EXPECT_GT(info.reception_timestamp_ns, 0);
    }
  }
  // A copying write is lent in place too, and vice versa.
  const auto payload = make_payload(64, 9);
  ASSERT_TRUE(writer->write(payload.data(), payload.size()).ok());
  bool called = false;
  ASSERT_TRUE(wait_until(
      [&] {
        return remote->take_in_place([&](const std::uint8_t* data, std::size_t n, const SampleInfo&) {
          called = std::vector<std::uint8_t>(data, data + n) == payload;
        });
      },
      5s));
  EXPECT_TRUE(called);
  ASSERT_TRUE(writer
                  ->write_in_place(payload.size(),
                                   [&](std::uint8_t* dst) {
                                     std::copy(payload.begin(), payload.end(), dst);
                                     return Status::success();
                                   })
                  .ok());
  SerializedSample s;
  ASSERT_TRUE(take_one(*remote, s));
  EXPECT_EQ(s.data, payload);

  // A fill that fails: its Status comes back and nothing is sent.
  const Status st = writer->write_in_place(16, [](std::uint8_t*) { return Status::error("no can do"); });
  EXPECT_FALSE(st.ok());
  EXPECT_EQ(st.message(), "no can do");
  EXPECT_FALSE(writer->write_in_place(3, [](std::uint8_t*) { return Status::success(); }).ok());
  std::this_thread::sleep_for(200ms);
  EXPECT_FALSE(remote->take_in_place([](const std::uint8_t*, std::size_t, const SampleInfo&) {
    ADD_FAILURE() << "a sample arrived after a failed fill";
  }));
  // Drain the local reader (it also got the copying writes).
  while (local->take(s)) {
  }
}

TEST_F(BackendTest, ReliableKeepLastDeliversInWriteOrder) {
  const std::string topic = unique_topic("order");
  QosProfile qos = QosProfile::default_profile();
  qos.depth = 100;
  auto reader = b_->create_reader(topic, kType, qos);
  auto writer = a_->create_writer(topic, kType, qos);
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 1; }, 5s));
  constexpr int kCount = 60;
  for (int i = 0; i < kCount; ++i) {
    const auto p = make_payload(64 + i, static_cast<std::uint64_t>(i));
    ASSERT_TRUE(writer->write(p.data(), p.size()).ok());
  }
  SerializedSample s;
  for (int i = 0; i < kCount; ++i) {
    ASSERT_TRUE(take_one(*reader, s)) << "sample " << i;
    EXPECT_EQ(s.data, test::as_transmitted(make_payload(64 + i, static_cast<std::uint64_t>(i)))) << "sample " << i;
  }
  EXPECT_FALSE(reader->take(s));
}

TEST_F(BackendTest, TransientLocalLateJoinerGetsLastSamples) {
  const std::string topic = unique_topic("latched");
  QosProfile qos = QosProfile::default_profile();
  qos.durability = Durability::transient_local;
  qos.depth = 3;
  auto writer = a_->create_writer(topic, kType, qos);
  for (int i = 0; i < 5; ++i) {
    const auto p = make_payload(32, static_cast<std::uint64_t>(100 + i));
    ASSERT_TRUE(writer->write(p.data(), p.size()).ok());
  }
  auto reader = b_->create_reader(topic, kType, qos);
  SerializedSample s;
  for (int i = 2; i < 5; ++i) {
    ASSERT_TRUE(take_one(*reader, s)) << "historical sample " << i;
    EXPECT_EQ(s.data, make_payload(32, static_cast<std::uint64_t>(100 + i)));
  }
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(reader->take(s)) << "only the last 3 samples (the writer's depth) are kept";
}

TEST_F(BackendTest, BestEffortWriterAndReliableReaderReportIncompatibleQos) {
  const std::string topic = unique_topic("incompatible");
  std::mutex m;
  std::vector<QosEvent> reader_events;
  auto reader = b_->create_reader(topic, kType, QosProfile::default_profile());
  reader->set_on_qos_event([&](const QosEvent& e) {
    std::lock_guard<std::mutex> lock(m);
    reader_events.push_back(e);
  });
  auto writer = a_->create_writer(topic, kType, QosProfile::sensor_data());
  ASSERT_TRUE(wait_until([&] { return reader->qos_event_counts().incompatible_qos >= 1; }, 5s));
  ASSERT_TRUE(wait_until([&] { return writer->qos_event_counts().incompatible_qos >= 1; }, 5s));
  EXPECT_EQ(writer->matched_readers(), 0);
  EXPECT_EQ(reader->matched_writers(), 0);
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_FALSE(reader_events.empty());
    EXPECT_EQ(reader_events.back().kind, QosEventKind::requested_incompatible_qos);
    EXPECT_EQ(reader_events.back().policy, "reliability");
  }
  const auto check = check_qos_compatibility(writer->qos(), reader->qos());
  EXPECT_FALSE(check.compatible);
  EXPECT_NE(check.reason.find("reliability"), std::string::npos);
}

TEST_F(BackendTest, DiscoveryReportsWriterWithTypeQosAndUserDataUntilDestroyed) {
  const std::string topic = unique_topic("discovered");
  std::mutex m;
  std::vector<GraphEvent> events;
  b_->set_graph_listener([&](const GraphEvent& e) {
    std::lock_guard<std::mutex> lock(m);
    events.push_back(e);
  });
  auto find = [&](bool alive) {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& e : events) {
      if (e.kind == EntityKind::writer && e.topic == topic && e.alive == alive) {
        return std::optional<GraphEvent>(e);
      }
    }
    return std::optional<GraphEvent>();
  };
  QosProfile qos = QosProfile::default_profile();
  qos.durability = Durability::transient_local;
  qos.depth = 7;
  WriterOptions wo;
  wo.user_data = "typehash=RIHS01_0123;";
  auto writer = a_->create_writer(topic, kType, qos, wo);
  const Gid writer_gid = writer->gid();

  ASSERT_TRUE(wait_until([&] { return find(true).has_value(); }, 5s));
  const GraphEvent up = *find(true);
  EXPECT_EQ(up.gid, writer_gid);
  EXPECT_EQ(up.participant_gid, a_->gid());
  EXPECT_EQ(up.type, kType);
  EXPECT_EQ(up.qos.reliability, Reliability::reliable);
  EXPECT_EQ(up.qos.durability, Durability::transient_local);
  EXPECT_EQ(up.qos.history, History::keep_last);
  EXPECT_EQ(up.qos.depth, 7);
  EXPECT_EQ(up.user_data, "typehash=RIHS01_0123;");
  EXPECT_FALSE(up.own);

  bool in_snapshot = false;
  for (const auto& e : b_->graph_snapshot()) {
    in_snapshot = in_snapshot || e.gid == writer_gid;
  }
  EXPECT_TRUE(in_snapshot);

  writer.reset();
  ASSERT_TRUE(wait_until([&] { return find(false).has_value(); }, 5s));
  EXPECT_EQ(find(false)->gid, writer_gid);
  for (const auto& e : b_->graph_snapshot()) {
    EXPECT_NE(e.gid, writer_gid) << "destroyed writer still in the snapshot";
  }
  b_->set_graph_listener({});
}

TEST_F(BackendTest, GraphListenerReplaysOwnEntitiesAndParticipantUserData) {
  const std::string topic = unique_topic("own");
  auto reader = a_->create_reader(topic, kType, QosProfile::sensor_data());
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& e : a_->graph_snapshot()) {
          if (e.gid == reader->gid()) return true;
        }
        return false;
      },
      5s));
  std::vector<GraphEvent> replayed;
  a_->set_graph_listener([&](const GraphEvent& e) { replayed.push_back(e); });
  a_->set_graph_listener({});  // replay happens before the first call returns
  bool saw_reader = false;
  bool saw_participant = false;
  for (const auto& e : replayed) {
    if (e.gid == reader->gid()) {
      saw_reader = true;
      EXPECT_TRUE(e.own);
      EXPECT_EQ(e.kind, EntityKind::reader);
      EXPECT_EQ(e.qos.reliability, Reliability::best_effort);
    }
    if (e.gid == a_->gid()) {
      saw_participant = true;
      EXPECT_EQ(e.kind, EntityKind::participant);
      EXPECT_EQ(e.user_data, "enclave=/;");
    }
  }
  EXPECT_TRUE(saw_reader);
  EXPECT_TRUE(saw_participant);
}

TEST_F(BackendTest, GraphListenerMayCreateEntities) {
  const std::string topic = unique_topic("react");
  std::mutex m;
  std::unique_ptr<Reader> reacting_reader;
  a_->set_graph_listener([&](const GraphEvent& e) {
    if (e.kind == EntityKind::writer && e.topic == topic && e.alive) {
      std::lock_guard<std::mutex> lock(m);
      if (!reacting_reader) {
        reacting_reader = a_->create_reader(topic, kType, QosProfile::default_profile());
      }
    }
  });
  auto writer = b_->create_writer(topic, kType, QosProfile::default_profile());
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 1; }, 5s));
  a_->set_graph_listener({});
  std::lock_guard<std::mutex> lock(m);
  ASSERT_TRUE(reacting_reader != nullptr);
  EXPECT_EQ(reacting_reader->matched_writers(), 1);
}

TEST_F(BackendTest, IgnoreLocalSkipsOwnParticipantsWriters) {
  const std::string topic = unique_topic("ignore_local");
  ReaderOptions ro;
  ro.ignore_local = true;
  // Transient-local: the sample reaches the other reader even if the writer
  // matches it only after the write (with Fast DDS, the writer may count the
  // own participant's reader first).
  QosProfile qos = QosProfile::default_profile();
  qos.durability = Durability::transient_local;
  auto own_reader = a_->create_reader(topic, kType, qos, ro);
  auto other_reader = b_->create_reader(topic, kType, qos, ro);
  auto writer = a_->create_writer(topic, kType, qos);
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() >= 1 && other_reader->matched_writers() == 1; }, 5s));
  const auto p = make_payload(100, 7);
  ASSERT_TRUE(writer->write(p.data(), p.size()).ok());
  SerializedSample s;
  ASSERT_TRUE(take_one(*other_reader, s));
  EXPECT_EQ(s.data, p);
  ASSERT_TRUE(writer->wait_for_acknowledgments(2'000'000'000).ok());
  EXPECT_FALSE(own_reader->take(s)) << "a reader with ignore_local got its own participant's sample";
  EXPECT_EQ(own_reader->matched_writers(), 0);
}

TEST_F(BackendTest, DataAvailableAndMatchedCallbacksFire) {
  const std::string topic = unique_topic("callbacks");
  auto reader = b_->create_reader(topic, kType, QosProfile::default_profile());
  std::atomic<int> data_calls{0};
  std::atomic<int> matched_now{-1};
  reader->set_on_data_available([&] { ++data_calls; });
  reader->set_on_matched([&](const MatchedStatus& st) { matched_now = st.current_count; });
  auto writer = a_->create_writer(topic, kType, QosProfile::default_profile());
  ASSERT_TRUE(wait_until([&] { return matched_now.load() == 1; }, 5s));
  // The reader may see the match before the writer does (Fast DDS): a volatile
  // sample written before the writer has matched the reader goes to no one.
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 1; }, 5s));
  const auto p = make_payload(10, 3);
  ASSERT_TRUE(writer->write(p.data(), p.size()).ok());
  ASSERT_TRUE(wait_until([&] { return data_calls.load() >= 1; }, 5s));
  SerializedSample s;
  EXPECT_TRUE(reader->take(s));
  writer.reset();
  EXPECT_TRUE(wait_until([&] { return matched_now.load() == 0; }, 5s));
}

TEST_F(BackendTest, WriteRejectsSampleWithoutEncapsulationHeader) {
  auto writer = a_->create_writer(unique_topic("short"), kType, QosProfile::default_profile());
  const std::uint8_t bytes[3] = {0, 1, 0};
  const Status st = writer->write(bytes, sizeof bytes);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("4-byte encapsulation header"), std::string::npos);
}

TEST_F(BackendTest, CreateRejectsBadNamesAndQos) {
  EXPECT_THROW(a_->create_writer("", kType, QosProfile::default_profile()), std::invalid_argument);
  EXPECT_THROW(a_->create_reader("rt/" + std::string(300, 'x'), kType, QosProfile::default_profile()),
               std::invalid_argument);
  EXPECT_THROW(a_->create_writer(unique_topic("t"), "", QosProfile::default_profile()), std::invalid_argument);
  QosProfile bad = QosProfile::default_profile();
  bad.depth = 0;
  EXPECT_THROW(a_->create_reader(unique_topic("t"), kType, bad), std::invalid_argument);
  WriterOptions wo;
  wo.max_blocking_time = 0;
  EXPECT_THROW(a_->create_writer(unique_topic("t"), kType, QosProfile::default_profile(), wo),
               std::invalid_argument);
}

TEST_F(BackendTest, MissedDeadlineIsCountedOnBothSides) {
  const std::string topic = unique_topic("deadline");
  QosProfile qos = QosProfile::default_profile();
  qos.deadline = 20'000'000;  // 20 ms
  auto reader = b_->create_reader(topic, kType, qos);
  std::atomic<int> reader_deadline_events{0};
  reader->set_on_qos_event([&](const QosEvent& e) {
    if (e.kind == QosEventKind::requested_deadline_missed) ++reader_deadline_events;
  });
  auto writer = a_->create_writer(topic, kType, qos);
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 1; }, 5s));
  const auto p = make_payload(8, 4);
  ASSERT_TRUE(writer->write(p.data(), p.size()).ok());
  // Nothing more is written, so both sides miss the 20 ms deadline.
  EXPECT_TRUE(wait_until([&] { return reader->qos_event_counts().deadline_missed >= 1; }, 5s));
  EXPECT_TRUE(wait_until([&] { return writer->qos_event_counts().deadline_missed >= 1; }, 5s));
  EXPECT_GE(reader_deadline_events.load(), 1);
}

TEST_F(BackendTest, ParticipantGidsDifferAndDomainIsReported) {
  EXPECT_NE(a_->gid(), b_->gid());
  EXPECT_EQ(a_->gid(), a_->gid().participant());
  EXPECT_EQ(a_->domain_id(), test::test_domain_id());
  EXPECT_THROW(load_middleware(MANTIS_RMW_TEST_BACKEND).create_participant(kMaxDomainId + 1, {}), std::invalid_argument);
}

}  // namespace
}  // namespace mantis::rmw

namespace mantis::rmw {
namespace {

TEST(BackendConfig, LoadedImplementationIsTheBackendUnderTest) {
  EXPECT_EQ(load_middleware(MANTIS_RMW_TEST_BACKEND).name(), MANTIS_RMW_TEST_BACKEND);
}

#ifdef MANTIS_RMW_TEST_CYCLONEDDS
// Outside the fixture, so no domain is open in this process yet.
TEST(CycloneConfig, UserCycloneddsUriIsAppliedAfterOurs) {
  ParticipantOptions options;
  options.localhost_only = true;
  // An invalid value in the user's configuration must reach Cyclone (and
  // fail domain creation with a message naming the configuration).
  setenv("CYCLONEDDS_URI", "<CycloneDDS><Domain><General><FragmentSize>bogus</FragmentSize></General></Domain></CycloneDDS>",
         1);
  std::string message;
  try {
    load_middleware(MANTIS_RMW_TEST_BACKEND).create_participant(test::test_domain_id(), options);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  unsetenv("CYCLONEDDS_URI");
  EXPECT_NE(message.find("cannot create Cyclone DDS domain"), std::string::npos) << message;
  EXPECT_NE(message.find("<FragmentSize>bogus</FragmentSize>"), std::string::npos) << message;
  // Without it the same call works.
  EXPECT_NO_THROW(load_middleware(MANTIS_RMW_TEST_BACKEND).create_participant(test::test_domain_id(), options));
}
#endif

TEST(BackendConfig, ParticipantUserDataCarriesEnclaveAndExtras) {
  ParticipantOptions options;
  options.localhost_only = true;
  options.enclave = "/mantis/arm";
  options.user_data = "mantis=1;";
  auto p = load_middleware(MANTIS_RMW_TEST_BACKEND).create_participant(test::test_domain_id(), options);
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& e : p->graph_snapshot()) {
          if (e.gid == p->gid()) return true;
        }
        return false;
      },
      5s));
  for (const auto& e : p->graph_snapshot()) {
    if (e.gid == p->gid()) {
      EXPECT_EQ(e.user_data, "enclave=/mantis/arm;mantis=1;");
      EXPECT_TRUE(e.own);
    }
  }
}

}  // namespace
}  // namespace mantis::rmw
