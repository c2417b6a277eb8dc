// Helper process for test_multiprocess: echoes every sample received on one
// topic back on another, byte for byte, on a loopback-only participant.
//
//   mantis_rmw_test_peer <domain> <in_topic> <out_topic> <count> <timeout_s> [<backend> [best_effort]]
//
// <backend> is the middleware to load (default "cyclonedds"); "best_effort"
// makes both endpoints best-effort and volatile (default: reliable,
// transient-local, keep_last 2).
// Exits 0 after echoing <count> samples, 1 on timeout or error, 2 on bad usage.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>

#include "mantis_rmw/loader.hpp"
#include "test_support.hpp"

int main(int argc, char** argv) {
  if (argc < 6 || argc > 8 || (argc == 8 && std::string(argv[7]) != "best_effort")) {
    std::fprintf(stderr, "usage: %s <domain> <in_topic> <out_topic> <count> <timeout_s> [<backend> [best_effort]]\n",
                 argv[0]);
    return 2;
  }
  using namespace mantis::rmw;
  try {
    const auto domain = static_cast<std::uint32_t>(std::stoul(argv[1]));
    const std::string in_topic = argv[2];
    const std::string out_topic = argv[3];
    const int count = std::stoi(argv[4]);
    const auto timeout = std::chrono::seconds(std::stoi(argv[5]));
    const std::string backend = argc >= 7 ? argv[6] : "cyclonedds";
    const bool best_effort = argc == 8;

    ParticipantOptions po;
    po.localhost_only = true;
    auto participant = load_middleware(backend).create_participant(domain, po);
    QosProfile qos = QosProfile::default_profile();
    qos.depth = 2;
    // A sample written before the remote reader has matched our writer (discovery
    // is not symmetric in time, notably across vendors) still reaches it.
    qos.durability = Durability::transient_local;
    if (best_effort) {
      qos.reliability = Reliability::best_effort;
      qos.durability = Durability::volatile_;
    }
    WriterOptions wo;
    wo.max_blocking_time = 5'000'000'000;
    auto reader = participant->create_reader(in_topic, "mantis_msgs::msg::dds_::Blob_", qos);
    auto writer = participant->create_writer(out_topic, "mantis_msgs::msg::dds_::Blob_", qos, wo);

    const auto deadline = std::chrono::steady_clock::now() + timeout;
    SerializedSample s;
    int echoed = 0;
    while (echoed < count) {
      if (std::chrono::steady_clock::now() > deadline) {
        std::fprintf(stderr, "test_peer: timeout after echoing %d of %d samples\n", echoed, count);
        return 1;
      }
      if (!reader->take(s)) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        continue;
      }
      const Status st = writer->write(s.data.data(), s.data.size(), s.info.source_timestamp_ns);
      if (!st.ok()) {
        std::fprintf(stderr, "test_peer: %s\n", st.message().c_str());
        return 1;
      }
      ++echoed;
    }
    // Let the last echo be acknowledged before the participant goes away.
    const Status acked = writer->wait_for_acknowledgments(5'000'000'000);
    if (!acked.ok()) {
      std::fprintf(stderr, "test_peer: %s\n", acked.message().c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "test_peer: %s\n", e.what());
    return 1;
  }
}
