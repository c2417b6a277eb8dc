// mantis-bench-rmw: round-trip latency of serialised samples between two
// processes through the mantis_rmw middleware (loopback by default).
//
// The benchmark spawns itself as an echo peer (`mantis-bench-rmw echo ...`),
// then for each sample size writes one sample at a time on a ping topic and
// waits for the peer to write it back on a pong topic. Reliable, volatile,
// keep_last 2 (the ROS "default" profile with a smaller depth).
//
// --wake thread (default): both processes take and write on their main
// thread, woken by the data-available callback through a condition variable,
// as an executor does. --wake callback: both reply from inside the
// data-available callback (on the middleware's receive thread), as ddsperf's
// default listener mode does; the difference between the two is the cost of
// the thread hand-offs. --spin-us N (with --wake thread) lets the woken
// thread poll up to N microseconds, yielding, before it sleeps.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mantis_rmw/loader.hpp"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
using namespace mantis::rmw;

constexpr const char* kType = "mantis_msgs::msg::dds_::BenchBlob_";
constexpr std::size_t kStopSize = 4;  // a header-only sample tells the echo to exit

// --wake thread: the thread that takes and writes sleeps here and the
// data-available callback wakes it. With spin_us > 0 it first polls the flag
// for up to that long (no futex sleep, so no wake-up latency when the sample
// comes within the spin), then blocks.
struct Waker {
  std::mutex m;
  std::condition_variable cv;
  std::atomic<bool> pending{false};
  std::chrono::microseconds spin{0};
  void notify() {
    pending.store(true, std::memory_order_release);
    { std::lock_guard<std::mutex> lock(m); }
    cv.notify_one();
  }
  // Waits for a notification; false on timeout.
  bool wait(std::chrono::milliseconds timeout) {
    if (spin.count() > 0) {
      const auto until = Clock::now() + spin;
      do {
        if (pending.exchange(false, std::memory_order_acquire)) return true;
        std::this_thread::yield();  // let the middleware's receive thread have this core
      } while (Clock::now() < until);
    }
    std::unique_lock<std::mutex> lock(m);
    const bool got = cv.wait_for(lock, timeout, [&] { return pending.load(std::memory_order_acquire); });
    pending.store(false);
    return got;
  }
};

QosProfile bench_qos() {
  QosProfile q = QosProfile::default_profile();
  q.depth = 2;
  return q;
}

// Empty name: MANTIS_RMW_IMPLEMENTATION (default cyclonedds).
Middleware& middleware(const std::string& name) { return name.empty() ? load_middleware() : load_middleware(name); }

std::unique_ptr<Participant> make_participant(const std::string& rmw, std::uint32_t domain, bool localhost_only) {
  ParticipantOptions po = ParticipantOptions::from_environment();
  po.localhost_only = po.localhost_only || localhost_only;
  return middleware(rmw).create_participant(domain, po);
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    out.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

// Runs `args` (args[0] is the program) to completion; with `capture`, returns
// its stdout. Throws naming the command when it cannot start or fails.
std::string run_child(std::vector<std::string> args, bool capture, char** envp = environ) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int fds[2] = {-1, -1};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (capture) {
    if (pipe(fds) != 0) throw std::runtime_error("cannot create a pipe for the benchmark child");
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
  }
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), envp);
  posix_spawn_file_actions_destroy(&actions);
  std::string out;
  if (capture) {
    close(fds[1]);
    if (rc == 0) {
      char buf[4096];
      for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
    }
    close(fds[0]);
  }
  if (rc != 0) throw std::runtime_error("cannot spawn " + args[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("benchmark run '" + args[2] + "' failed (see its messages above)");
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

// This process's environment without DDS Security variables, plus `extra`.
std::vector<std::string> environment_with(const std::vector<std::string>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv = *e;
    if (kv.rfind("MANTIS_SECURITY_", 0) == 0 || kv.rfind("ROS_SECURITY_", 0) == 0) continue;
    env.push_back(kv);
  }
  env.insert(env.end(), extra.begin(), extra.end());
  return env;
}

// Echo replying from the data-available callback (--wake callback).
int run_echo_in_callback(Reader& reader, Writer& writer) {
  std::mutex m;
  std::condition_variable cv;
  bool stop = false;
  std::string error;
  auto last_activity = Clock::now();
  SerializedSample s;
  auto drain = [&] {
    std::lock_guard<std::mutex> lock(m);
    while (!stop && reader.take(s)) {
      last_activity = Clock::now();
      if (s.data.size() == kStopSize) {
        stop = true;
        break;
      }
      const Status st = writer.write(s.data.data(), s.data.size());
      if (!st.ok()) {
        error = st.message();
        stop = true;
      }
    }
    if (stop) cv.notify_one();
  };
  reader.set_on_data_available(drain);
  drain();
  std::unique_lock<std::mutex> lock(m);
  while (!stop) {
    cv.wait_for(lock, std::chrono::milliseconds(100));
    if (Clock::now() - last_activity > std::chrono::seconds(60)) {
      error = "idle for 60 s, exiting";
      break;
    }
  }
  lock.unlock();
  reader.set_on_data_available({});
  if (!error.empty()) {
    std::fprintf(stderr, "mantis-bench-rmw echo: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

int run_echo(const std::string& rmw, std::uint32_t domain, bool localhost_only, const std::string& ping,
             const std::string& pong, bool wake_in_callback, int spin_us) {
  auto participant = make_participant(rmw, domain, localhost_only);
  WriterOptions wo;
  wo.max_blocking_time = 10'000'000'000;
  auto reader = participant->create_reader(ping, kType, bench_qos());
  auto writer = participant->create_writer(pong, kType, bench_qos(), wo);
  if (wake_in_callback) return run_echo_in_callback(*reader, *writer);
  Waker waker;
  waker.spin = std::chrono::microseconds(spin_us);
  reader->set_on_data_available([&] { waker.notify(); });
  SerializedSample s;
  auto last_activity = Clock::now();
  for (;;) {
    while (reader->take(s)) {
      last_activity = Clock::now();
      if (s.data.size() == kStopSize) {
        return 0;
      }
      const Status st = writer->write(s.data.data(), s.data.size());
      if (!st.ok()) {
        std::fprintf(stderr, "mantis-bench-rmw echo: %s\n", st.message().c_str());
        return 1;
      }
    }
    waker.wait(std::chrono::milliseconds(100));
    if (Clock::now() - last_activity > std::chrono::seconds(60)) {
      std::fprintf(stderr, "mantis-bench-rmw echo: idle for 60 s, exiting\n");
      return 1;
    }
  }
}

std::size_t parse_size(const std::string& text) {
  std::size_t pos = 0;
  const unsigned long long v = std::stoull(text, &pos);
  const std::string unit = text.substr(pos);
  if (unit.empty() || unit == "B") return v;
  if (unit == "K" || unit == "KB" || unit == "KiB") return v * 1024;
  if (unit == "M" || unit == "MB" || unit == "MiB") return v * 1024 * 1024;
  throw std::invalid_argument("--sizes: '" + text + "' is not a size like 1K, 256K or 8M");
}

struct Result {
  std::size_t size = 0;
  int iterations = 0;
  int timeouts = 0;
  double p50_us = 0, p90_us = 0, max_us = 0, min_us = 0;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

// --wake callback: each pong's data-available callback writes the next ping.
// Fills `rtts` (after `warmup` round trips); a ping unanswered for 5 s counts
// as a timeout and the next one is sent.
void measure_in_callback(Writer& writer, Reader& reader, const std::vector<std::uint8_t>& payload, int warmup,
                         int iterations, std::vector<double>& rtts, int& timeouts) {
  std::mutex m;
  std::condition_variable cv;
  const int total = warmup + iterations;
  int sent = 0;
  int answered = 0;
  Clock::time_point t0;
  std::string error;
  SerializedSample s;
  auto send_locked = [&] {
    t0 = Clock::now();
    ++sent;
    const Status st = writer.write(payload.data(), payload.size());
    if (!st.ok()) error = st.message();
  };
  reader.set_on_data_available([&] {
    std::lock_guard<std::mutex> lock(m);
    bool got = false;
    while (reader.take(s)) got = true;
    if (!got || answered >= sent || !error.empty()) return;
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (answered >= warmup) rtts.push_back(us);
    ++answered;
    if (sent < total) {
      send_locked();
    } else {
      // Wake the waiting thread only at the end: waking it on every round
      // trip would add a thread switch that ddsperf's listener mode lacks.
      cv.notify_one();
    }
  });
  std::unique_lock<std::mutex> lock(m);
  send_locked();
  while (answered < total && error.empty()) {
    const int before = answered;
    // A pong within 5 s moves `answered`: the predicate is checked again on
    // the timeout, so progress without a notification is no timeout.
    if (!cv.wait_for(lock, std::chrono::seconds(5),
                     [&] { return answered >= total || answered != before || !error.empty(); }) ) {
      if (answered >= warmup) ++timeouts;
      answered = sent;
      if (sent < total) send_locked();
    }
  }
  lock.unlock();
  reader.set_on_data_available({});
  if (!error.empty()) throw std::runtime_error(error);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Round-trip latency of serialised samples between two processes through mantis_rmw "
      "(implementation from --rmw, else MANTIS_RMW_IMPLEMENTATION, default cyclonedds). Spawns itself as the "
      "echo peer."};
  std::string sizes_text = "1K,16K,256K,1M,4M,8M";
  int iterations = 100;
  int warmup = 5;
  std::uint32_t domain = 1 + static_cast<std::uint32_t>(getpid()) % 200;
  bool localhost_only = true;
  bool json = false;
  app.add_option("--sizes", sizes_text, "comma-separated sample sizes (bytes, K, M)")->capture_default_str();
  app.add_option("--iterations", iterations, "timed round trips per size")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--warmup", warmup, "untimed round trips per size")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id (default: derived from the pid)")->check(CLI::Range(0, 232));
  app.add_flag("!--network", localhost_only, "use every interface instead of loopback only");
  app.add_flag("--json", json, "print exactly one JSON object on stdout");
  std::string rmw_text;
  std::string peer_rmw;
  app.add_option("--rmw", rmw_text,
                 "middleware(s) to measure, e.g. fastdds or cyclonedds,fastdds (several: one run each, in turn, "
                 "in one table or one JSON object with \"runs\")");
  app.add_option("--peer-rmw", peer_rmw, "middleware of the echo peer (default: the measured one), e.g. for a "
                                         "cross-vendor round trip");
  std::string secure_keystore;
  std::string secure_enclave = "/mantis_bench";
  app.add_option("--secure", secure_keystore,
                 "also measure with DDS Security (Enforce) on this keystore: one plain and one secured run per "
                 "middleware, same sizes, in one table or JSON object (\"runs\" with \"secure\")")
      ->check(CLI::ExistingDirectory);
  app.add_option("--secure-enclave", secure_enclave,
                 "enclave of both processes in the secured run (create it with `mantis security create-enclave "
                 "KEYSTORE /mantis_bench`)")
      ->capture_default_str();
  std::string wake = "thread";
  app.add_option("--wake", wake,
                 "where samples are handled: 'thread' (a waiting thread woken by the data-available callback, "
                 "as an executor) or 'callback' (replies written inside the callback, as ddsperf's listener mode)")
      ->check(CLI::IsMember({"thread", "callback"}))
      ->capture_default_str();
  int spin_us = 0;
  app.add_option("--spin-us", spin_us,
                 "--wake thread only: the woken thread polls for up to this many microseconds before it "
                 "sleeps (0: sleep at once)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  std::string ping, pong;
  auto* echo = app.add_subcommand("echo", "(internal) run as the echo peer");
  echo->add_option("--ping", ping)->required();
  echo->add_option("--pong", pong)->required();
  CLI11_PARSE(app, argc, argv);

  try {
    if (*echo) {
      return run_echo(peer_rmw.empty() ? rmw_text : peer_rmw, domain, localhost_only, ping, pong,
                      wake == "callback", spin_us);
    }
    const std::vector<std::string> rmws = rmw_text.empty() ? std::vector<std::string>{} : split_commas(rmw_text);
    for (const auto& r : rmws) {
      if (r.empty()) throw std::invalid_argument("--rmw: empty middleware name in '" + rmw_text + "'");
    }
    if (!secure_keystore.empty()) {
      // Plain, then secured, per middleware; each run is a child process
      // whose environment carries (or lacks) the MANTIS_SECURITY_* variables.
      const std::vector<std::string> names = rmws.empty() ? std::vector<std::string>{""} : rmws;
      std::vector<std::string> outputs;
      std::uint32_t run = 0;
      for (const auto& r : names) {
        for (const bool secure : {false, true}) {
          std::vector<std::string> args = {"/proc/self/exe", "--sizes", sizes_text, "--wake", wake, "--spin-us",
                                           std::to_string(spin_us), "--iterations",
                                           std::to_string(iterations), "--warmup", std::to_string(warmup),
                                           "--domain", std::to_string((domain + run++) % (kMaxDomainId - 1))};
          if (!r.empty()) {
            args.push_back("--rmw");
            args.push_back(r);
          }
          if (!peer_rmw.empty()) {
            args.push_back("--peer-rmw");
            args.push_back(peer_rmw);
          }
          if (!localhost_only) args.push_back("--network");
          if (json) args.push_back("--json");
          std::vector<std::string> env = environment_with(
              secure ? std::vector<std::string>{"MANTIS_SECURITY_ENABLE=true",
                                                "MANTIS_SECURITY_KEYSTORE=" + secure_keystore,
                                                "MANTIS_SECURITY_STRATEGY=Enforce",
                                                "MANTIS_SECURITY_ENCLAVE_OVERRIDE=" + secure_enclave}
                     : std::vector<std::string>{});
          std::vector<char*> envp;
          for (auto& e : env) envp.push_back(e.data());
          envp.push_back(nullptr);
          if (!json) {
            std::printf("== %s%s, %s\n", r.empty() ? "default middleware" : r.c_str(),
                        peer_rmw.empty() ? "" : (" <-> " + peer_rmw).c_str(),
                        secure ? ("DDS Security (" + secure_enclave + ")").c_str() : "plain");
            std::fflush(stdout);
          }
          std::string out = run_child(std::move(args), json, envp.data());
          if (json) {
            // {"benchmark":...} -> {"secure":true,"benchmark":...}
            out.insert(1, std::string("\"secure\":") + (secure ? "true" : "false") + ",");
          } else {
            std::printf("\n");
          }
          outputs.push_back(out);
        }
      }
      if (json) {
        std::printf("{\"benchmark\":\"rmw_roundtrip_secure_vs_plain\",\"runs\":[");
        for (std::size_t i = 0; i < outputs.size(); ++i) std::printf("%s%s", i ? "," : "", outputs[i].c_str());
        std::printf("]}\n");
      }
      return 0;
    }
    if (rmws.size() > 1) {
      // A process loads one middleware: run this program once per name.
      std::vector<std::string> outputs;
      for (std::size_t i = 0; i < rmws.size(); ++i) {
        std::vector<std::string> args = {"/proc/self/exe", "--rmw", rmws[i], "--sizes", sizes_text,
                                         "--wake", wake, "--spin-us", std::to_string(spin_us), "--iterations",
                                         std::to_string(iterations), "--warmup",
                                         std::to_string(warmup), "--domain",
                                         std::to_string((domain + i) % (kMaxDomainId + 1))};
        if (!peer_rmw.empty()) {
          args.push_back("--peer-rmw");
          args.push_back(peer_rmw);
        }
        if (!localhost_only) args.push_back("--network");
        if (json) args.push_back("--json");
        if (!json) {
          std::printf("== %s%s\n", rmws[i].c_str(), peer_rmw.empty() ? "" : (" <-> " + peer_rmw).c_str());
          std::fflush(stdout);
        }
        outputs.push_back(run_child(std::move(args), json));
        if (!json) std::printf("\n");
      }
      if (json) {
        std::printf("{\"benchmark\":\"rmw_roundtrip_compare\",\"runs\":[");
        for (std::size_t i = 0; i < outputs.size(); ++i) std::printf("%s%s", i ? "," : "", outputs[i].c_str());
        std::printf("]}\n");
      }
      return 0;
    }
    const std::string rmw = rmws.empty() ? std::string() : rmws.front();
    std::vector<std::size_t> sizes;
    for (std::size_t start = 0; start <= sizes_text.size();) {
      const std::size_t comma = std::min(sizes_text.find(',', start), sizes_text.size());
      const std::size_t sz = parse_size(sizes_text.substr(start, comma - start));
      if (sz <= kStopSize) {
        throw std::invalid_argument("--sizes: every size must exceed " + std::to_string(kStopSize) + " bytes");
      }
      sizes.push_back(sz);
      start = comma + 1;
    }

    ping = "rt/mantis_bench_rmw/" + std::to_string(getpid()) + "/ping";
    pong = "rt/mantis_bench_rmw/" + std::to_string(getpid()) + "/pong";
    auto participant = make_participant(rmw, domain, localhost_only);
    WriterOptions wo;
    wo.max_blocking_time = 10'000'000'000;
    auto writer = participant->create_writer(ping, kType, bench_qos(), wo);
    auto reader = participant->create_reader(pong, kType, bench_qos());
    Waker waker;
    waker.spin = std::chrono::microseconds(spin_us);
    reader->set_on_data_available([&] { waker.notify(); });

    std::vector<std::string> child_args = {"/proc/self/exe", "--domain", std::to_string(domain), "--wake", wake,
                                           "--spin-us", std::to_string(spin_us)};
    if (!localhost_only) child_args.push_back("--network");
    const std::string echo_rmw = peer_rmw.empty() ? std::string(middleware(rmw).name()) : peer_rmw;
    child_args.push_back("--rmw");
    child_args.push_back(echo_rmw);
    for (const auto& a : {std::string("echo"), std::string("--ping"), ping, std::string("--pong"), pong}) {
      child_args.push_back(a);
    }
    std::vector<char*> cargv;
    for (auto& a : child_args) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    pid_t child = -1;
    if (posix_spawn(&child, "/proc/self/exe", nullptr, nullptr, cargv.data(), environ) != 0) {
      throw std::runtime_error("cannot spawn the echo peer (/proc/self/exe echo)");
    }
    std::fprintf(stderr, "mantis-bench-rmw: %s (echo: %s), domain %u, echo pid %d; waiting for discovery\n",
                 std::string(middleware(rmw).name()).c_str(), echo_rmw.c_str(), domain, static_cast<int>(child));
    const auto discovery_deadline = Clock::now() + std::chrono::seconds(30);
    while (writer->matched_readers() < 1 || reader->matched_writers() < 1) {
      if (Clock::now() > discovery_deadline) {
        kill(child, SIGKILL);
        waitpid(child, nullptr, 0);
        throw std::runtime_error("echo peer not discovered within 30 s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }

    std::vector<Result> results;
    SerializedSample s;
    for (std::size_t size : sizes) {
      std::vector<std::uint8_t> payload(size, 0x5a);
      payload[0] = 0x00;
      payload[1] = 0x01;
      payload[2] = 0x00;
      payload[3] = 0x00;
      Result r;
      r.size = size;
      std::vector<double> rtts;
      if (wake == "callback") {
        measure_in_callback(*writer, *reader, payload, warmup, iterations, rtts, r.timeouts);
        reader->set_on_data_available([&] { waker.notify(); });
      }
      for (int i = 0; wake == "thread" && i < warmup + iterations; ++i) {
        const auto t0 = Clock::now();
        const Status st = writer->write(payload.data(), payload.size());
        if (!st.ok()) {
          throw std::runtime_error(st.message());
        }
        // Wait (up to 5 s) for the echo; the waker may also hold a stale
        // notification, hence the loop.
        const auto deadline = t0 + std::chrono::seconds(5);
        bool got = reader->take(s);
        while (!got && Clock::now() < deadline) {
          waker.wait(std::chrono::milliseconds(100));
          got = reader->take(s);
        }
        if (!got) {
          if (i >= warmup) ++r.timeouts;
          continue;
        }
        const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
        if (i >= warmup) rtts.push_back(us);
      }
      r.iterations = static_cast<int>(rtts.size());
      r.p50_us = percentile(rtts, 0.5);
      r.p90_us = percentile(rtts, 0.9);
      r.min_us = rtts.empty() ? 0 : *std::min_element(rtts.begin(), rtts.end());
      r.max_us = rtts.empty() ? 0 : *std::max_element(rtts.begin(), rtts.end());
      std::fprintf(stderr, "  %zu bytes done\n", size);
      results.push_back(r);
    }
    const std::uint8_t stop[kStopSize] = {0x00, 0x01, 0x00, 0x00};
    (void)writer->write(stop, sizeof stop);
    (void)writer->wait_for_acknowledgments(2'000'000'000);
    int status = 0;
    waitpid(child, &status, 0);

    if (json) {
      std::printf("{\"benchmark\":\"rmw_roundtrip\",\"implementation\":\"%s\",\"peer_implementation\":\"%s\","
                  "\"localhost_only\":%s,\"wake\":\"%s\",\"spin_us\":%d,\"results\":[",
                  std::string(middleware(rmw).name()).c_str(), echo_rmw.c_str(), localhost_only ? "true" : "false",
                  wake.c_str(), spin_us);
      for (std::size_t i = 0; i < results.size(); ++i) {
        const auto& r = results[i];
        std::printf("%s{\"size_bytes\":%zu,\"iterations\":%d,\"timeouts\":%d,\"min_us\":%.1f,\"p50_us\":%.1f,"
                    "\"p90_us\":%.1f,\"max_us\":%.1f,\"throughput_MBps\":%.1f}",
                    i ? "," : "", r.size, r.iterations, r.timeouts, r.min_us, r.p50_us, r.p90_us, r.max_us,
                    r.p50_us > 0 ? 2.0 * static_cast<double>(r.size) / r.p50_us : 0.0);
      }
      std::printf("]}\n");
    } else {
      std::printf("%-12s %6s %8s %10s %10s %10s %10s %12s\n", "size", "n", "timeouts", "min_us", "p50_us", "p90_us",
                  "max_us", "MB/s(2x/p50)");
      for (const auto& r : results) {
        std::printf("%-12zu %6d %8d %10.1f %10.1f %10.1f %10.1f %12.1f\n", r.size, r.iterations, r.timeouts, r.min_us,
                    r.p50_us, r.p90_us, r.max_us, r.p50_us > 0 ? 2.0 * static_cast<double>(r.size) / r.p50_us : 0.0);
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mantis-bench-rmw: %s\n", e.what());
    return 1;
  }
}
