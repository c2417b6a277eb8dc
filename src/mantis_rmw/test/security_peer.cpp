// Helper process for the DDS Security and multi-host tests.
//
//   mantis_rmw_security_peer pub|sub <domain|env> <topic> <seconds> <marker> [local]
//
// <domain> "env" takes ROS_DOMAIN_ID.
// The middleware comes from MANTIS_RMW_IMPLEMENTATION and DDS Security from
// MANTIS_SECURITY_* / ROS_SECURITY_* (as any Mantis process); ROS_LOCALHOST_ONLY
// and the peer variables apply too. "local" forces a loopback-only participant.
// pub: writes sample k (k = 0, 1, ...) every 20 ms for <seconds>: CDR header,
//      then "<marker>:<k>;" repeated to 512 bytes. Reliable, volatile, keep_last 100.
//      MANTIS_TEST_SAMPLE_BYTES (e.g. 4194304) and MANTIS_TEST_PERIOD_MS change the
//      size and the period (large samples: the marker text, then zero bytes).
// sub: takes samples for <seconds> (or until it saw sample 0..N-1 where N is
//      MANTIS_TEST_EXPECT, if set) and prints "received <n> first <k0> last <k1> missing <m>"
//      counting samples that carry <marker> (m = gaps between first and last); before
//      that, "first sample <k>" as soon as the first one arrives.
// The publisher prints "wrote <n>" at the end. Both print "ready" once their endpoint
// exists. Exit: 0 done, 3 participant or endpoint refused (message on stderr), 2 usage,
// 1 other error.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>
#include <string>
#include <thread>

#include "mantis_rmw/loader.hpp"

int main(int argc, char** argv) {
  if (argc != 6 && argc != 7) {
    std::fprintf(stderr, "usage: %s pub|sub <domain|env> <topic> <seconds> <marker> [local]\n", argv[0]);
    return 2;
  }
  using namespace mantis::rmw;
  using Clock = std::chrono::steady_clock;
  const std::string role = argv[1];
  // "env": ROS_DOMAIN_ID, as Mantis processes take it.
  const std::uint32_t domain =
      std::string(argv[2]) == "env" ? domain_id_from_environment() : static_cast<std::uint32_t>(std::stoul(argv[2]));
  const std::string topic = argv[3];
  const auto duration = std::chrono::milliseconds(static_cast<long>(std::stod(argv[4]) * 1000));
  const std::string marker = argv[5];
  const char* expect_env = std::getenv("MANTIS_TEST_EXPECT");
  const long expect = expect_env != nullptr ? std::atol(expect_env) : 0;
  const char* size_env = std::getenv("MANTIS_TEST_SAMPLE_BYTES");
  const char* period_env = std::getenv("MANTIS_TEST_PERIOD_MS");
  const std::size_t sample_bytes = size_env != nullptr ? std::stoul(size_env) : 512;
  const long period_ms = period_env != nullptr ? std::atol(period_env) : 20;
  if (sample_bytes < 64 || period_ms <= 0) {
    std::fprintf(stderr, "security_peer: MANTIS_TEST_SAMPLE_BYTES must be >= 64 and MANTIS_TEST_PERIOD_MS > 0\n");
    return 2;
  }
  QosProfile qos = QosProfile::default_profile();
  qos.depth = 100;
  std::unique_ptr<Participant> participant;
  std::unique_ptr<Writer> writer;
  std::unique_ptr<Reader> reader;
  try {
    ParticipantOptions po = ParticipantOptions::from_environment();
    if (argc == 7 && std::string(argv[6]) == "local") {
      po.localhost_only = true;
    }
    participant = load_middleware().create_participant(domain, po);
    if (role == "pub") {
      WriterOptions wo;
      wo.max_blocking_time = 200'000'000;
      writer = participant->create_writer(topic, "mantis_msgs::msg::dds_::Blob_", qos, wo);
    } else if (role == "sub") {
      reader = participant->create_reader(topic, "mantis_msgs::msg::dds_::Blob_", qos);
    } else {
      std::fprintf(stderr, "security_peer: role must be pub or sub, got '%s'\n", role.c_str());
      return 2;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "security_peer: refused: %s\n", e.what());
    return 3;
  }
  std::printf("ready\n");
  std::fflush(stdout);
  try {
    const auto end = Clock::now() + duration;
    if (writer) {
      long k = 0;
      for (; Clock::now() < end; ++k) {
        const std::size_t body_bytes = sample_bytes - 4;
        std::string body;
        while (body.size() < std::min<std::size_t>(body_bytes, 508)) {
          body += marker + ":" + std::to_string(k) + ";";
        }
        body.resize(body_bytes, '\0');
        std::string cdr("\x00\x01\x00\x00", 4);
        cdr += body;
        const Status st = writer->write(reinterpret_cast<const std::uint8_t*>(cdr.data()), cdr.size());
        if (!st.ok()) {
          std::fprintf(stderr, "security_peer: %s\n", st.message().c_str());
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
      }
      std::printf("wrote %ld\n", k);
      return 0;
    }
    std::set<long> seen;
    SerializedSample s;
    while (Clock::now() < end) {
      if (!reader->take(s)) {
        if (expect > 0 && !seen.empty() && *seen.begin() == 0 && static_cast<long>(seen.size()) >= expect) {
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      const std::string text(s.data.begin(), s.data.end());
      const std::string prefix = marker + ":";
      if (text.size() > 4 && text.compare(4, prefix.size(), prefix) == 0) {
        const long k = std::atol(text.c_str() + 4 + prefix.size());
        if (seen.empty()) {
          std::printf("first sample %ld\n", k);
          std::fflush(stdout);
        }
        seen.insert(k);
      }
    }
    const long first = seen.empty() ? -1 : *seen.begin();
    const long last = seen.empty() ? -1 : *seen.rbegin();
    const long missing = seen.empty() ? 0 : (last - first + 1) - static_cast<long>(seen.size());
    std::printf("received %zu first %ld last %ld missing %ld\n", seen.size(), first, last, missing);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "security_peer: %s\n", e.what());
    return 1;
  }
}
