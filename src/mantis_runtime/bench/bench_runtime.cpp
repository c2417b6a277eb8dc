// mantis-bench-runtime: publish-to-callback latency inside a process
// (zero-copy), round-trip latency and throughput between two processes over
// UDP loopback, and the same sizes through Cyclone DDS's own ddsperf.
//
//   mantis-bench-runtime [--sizes 1K,64K,1M,4M,8M] [--seconds 2] [--repeat 1] [--json]
//
// What is compared (like for like with ddsperf's ping/pong):
// - Payload: for size N, ddsperf's default topic (KeyedSeq) carries an N-byte
//   sample, N + 4 CDR bytes with the encapsulation header; our Image's data is
//   sized so that its CDR is exactly N + 4 bytes too.
// - QoS: ping and pong are reliable, keep_last 1, volatile, as ddsperf's
//   (--depth changes ours only).
// - Configuration: ddsperf runs with CYCLONEDDS_URI set to the very string our
//   Cyclone plugin gives dds_create_domain() (mantis::rmw::cyclonedds_domain_config).
// - Latency: round trips. ddsperf prints half the round trip ((t_pong - t_ping) / 2,
//   see process_pong() in ddsperf.c), so its figure is doubled here. ddsperf is run
//   in both of its modes: "listener" (its default: the pong is written from
//   inside Cyclone's receive thread, no thread switch) and "waitset" (a thread
//   blocked in dds_waitset_wait takes and answers, one thread switch per hop, as
//   an executor has). Our processes always run callbacks on executor threads.
// - Start-up: our round trips are timed once the endpoints have matched, after
//   3 untimed ones; ddsperf's first one-second report (discovery, start-up) is
//   left out and the other reports' medians are weighed by their counts.
// - Throughput: ddsperf's publisher batches its writes (several samples per
//   datagram); ours is measured both ways, batched (PublisherOptions::
//   batch_writes, the figure compared) and one sample per datagram, and
//   counted on the receiver's middleware thread as ddsperf's sub (listener mode) counts.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "mantis_rmw/cyclonedds_config.hpp"
#include "mantis_rmw/loader.hpp"
#include "mantis_runtime/mantis.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "std_msgs/msg/u_int64.hpp"

extern char** environ;

using namespace std::chrono_literals;
using Image = sensor_msgs::msg::Image;
using Clock = std::chrono::steady_clock;

namespace {

// ping/pong QoS: reliable, volatile, keep_last g_depth (1 by default, as ddsperf's).
int g_depth = 1;
mantis::QoS pingpong_qos() { return mantis::QoS(static_cast<std::size_t>(g_depth)).reliable(); }

std::size_t parse_size(std::string s) {
  std::size_t mult = 1;
  if (!s.empty() && (s.back() == 'K' || s.back() == 'k')) mult = 1024;
  if (!s.empty() && (s.back() == 'M' || s.back() == 'm')) mult = 1024 * 1024;
  if (mult != 1) s.pop_back();
  std::size_t pos = 0;
  const unsigned long v = std::stoul(s, &pos);
  if (pos != s.size() || v == 0) throw std::invalid_argument("--sizes: bad size '" + s + "'");
  return v * mult;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

// An Image whose CDR (encapsulation header included) is `cdr_bytes` long, or
// as short as an Image gets.
std::unique_ptr<Image> make_image_cdr(std::size_t cdr_bytes) {
  auto img = std::make_unique<Image>();
  img->height = 1;
  img->encoding = "mono8";
  const std::size_t overhead = mantis_interfaces::serialized_size(*img);
  const std::size_t n = cdr_bytes > overhead ? cdr_bytes - overhead : 0;
  img->width = static_cast<std::uint32_t>(n);
  img->step = static_cast<std::uint32_t>(n);
  img->data.assign(n, 0x5a);
  return img;
}

// ddsperf's KeyedSeq sample of "size N": seq, keyval, sequence length (12
// bytes) and N - 12 octets, after the 4-byte header.
std::size_t ddsperf_cdr_bytes(std::size_t n) { return std::max<std::size_t>(n, 12) + 4; }

// This process's environment with CYCLONEDDS_URI replaced by `uri`.
std::vector<std::string> environment_with_uri(const std::string& uri) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::string_view(*e).rfind("CYCLONEDDS_URI=", 0) == 0) continue;
    env.emplace_back(*e);
  }
  env.push_back("CYCLONEDDS_URI=" + uri);
  return env;
}

// Starts args[0] (looked up in PATH) with stdout to `stdout_file` (default
// /dev/null), stderr to /dev/null and environment `env` (default: ours).
pid_t spawn(const std::vector<std::string>& args, const char* stdout_file = nullptr,
            const std::vector<std::string>* env = nullptr) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<char*> envp;
  if (env != nullptr) {
    for (const auto& e : *env) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, stdout_file ? stdout_file : "/dev/null",
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), env ? envp.data() : environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + args[0] + ": " + std::strerror(rc));
  return pid;
}

void stop(pid_t pid) {
  if (pid <= 0) return;
  ::kill(pid, SIGTERM);
  int st = 0;
  ::waitpid(pid, &st, 0);
}

int wait_exit(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string read_file(const std::string& path) {
  std::string out;
  if (std::FILE* f = std::fopen(path.c_str(), "r")) {
    std::array<char, 4096> buf{};
    std::size_t n = 0;
    while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) out.append(buf.data(), n);
    std::fclose(f);
  }
  std::remove(path.c_str());
  return out;
}

double median(std::vector<double> v) { return percentile(std::move(v), 0.5); }

// ---------------------------------------------------------------- peer modes

// Echo: /bench/ping -> /bench/pong (Image, zero-copy pass-through).
int run_echo() {
  auto ctx = mantis::init(0, nullptr);
  auto node = std::make_shared<mantis::Node>("bench_echo");
  auto pong = node->create_publisher<Image>("/bench/pong", pingpong_qos());
  auto ping = node->create_subscription<Image>(
      "/bench/ping", pingpong_qos(),
      [&](std::unique_ptr<Image> m) { pong->publish(std::move(m)); });
  // The same answered on the middleware's thread (ddsperf's listener mode).
  mantis::SubscriptionOptions on_mw;
  on_mw.deliver_on_middleware_thread = true;
  auto pong_mw = node->create_publisher<Image>("/bench/pong_mw", pingpong_qos());
  auto ping_mw = node->create_subscription<Image>(
      "/bench/ping_mw", pingpong_qos(), [&](std::unique_ptr<Image> m) { pong_mw->publish(std::move(m)); },
      on_mw);
  // Throughput sink: reports bytes/s measured between first and last sample. It counts on the
  // middleware's receive thread, as ddsperf's sub does in its default (listener) mode: with an
  // executor a third busy thread shares the two cores with the publisher and the receive thread.
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::int64_t> first_ns{0}, last_ns{0};
  auto sink = node->create_subscription<Image>(
      "/bench/flood", mantis::QoS(16).reliable().keep_all(), [&](std::shared_ptr<const Image> m) {
        const std::int64_t now = Clock::now().time_since_epoch().count();
        if (first_ns == 0) {
          first_ns = now;
        } else {
          bytes += m->data.size();
        }
        last_ns = now;
      },
      on_mw);
  auto report = node->create_publisher<std_msgs::msg::UInt64>("/bench/flood_rate", mantis::QoS(2).reliable());
  auto reset_sub = node->create_subscription<std_msgs::msg::UInt64>(
      "/bench/flood_done", mantis::QoS(2).reliable(), [&](const std_msgs::msg::UInt64&) {
        std_msgs::msg::UInt64 r;
        const double secs = static_cast<double>(last_ns - first_ns) * 1e-9;
        r.data = secs > 0 ? static_cast<std::uint64_t>(static_cast<double>(bytes) / secs) : 0;
        report->publish(r);
        bytes = 0;
        first_ns = 0;
        last_ns = 0;
      });
  mantis::spin(node);
  return 0;
}

struct Row {
  std::size_t bytes = 0;      // ddsperf's "size"
  std::size_t cdr_bytes = 0;  // on the wire per sample, both ours and ddsperf's
  double intra_p50 = 0, intra_p99 = 0, intra_xthread_p50 = 0;
  double inter_p50 = 0, inter_mb_s = 0, inter_unbatched_mb_s = 0;
  std::size_t inter_samples = 0;
  double inter_listener_p50 = 0;  // both sides deliver on the middleware thread
  std::size_t inter_listener_samples = 0;
  double ddsperf_p50 = 0, ddsperf_waitset_p50 = 0, ddsperf_mb_s = 0;  // round trips
  std::size_t ddsperf_samples = 0, ddsperf_waitset_samples = 0;
};

// Same thread: publish, then the executor runs the callback.
void measure_intra(Row& row, int iterations) {
  auto ctx = mantis::Context::make();
  auto node = std::make_shared<mantis::Node>("bench_intra", mantis::NodeOptions().context(ctx));
  auto pub = node->create_publisher<Image>("/bench/intra", 1);
  Clock::time_point t0;
  std::vector<double> lat;
  auto sub = node->create_subscription<Image>("/bench/intra", 1, [&](std::shared_ptr<const Image>) {
    lat.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  });
  mantis::SingleThreadedExecutor exec(ctx);
  exec.add_node(node);
  for (int i = 0; i < iterations; ++i) {
    auto img = make_image_cdr(row.cdr_bytes);
    t0 = Clock::now();
    pub->publish(std::move(img));
    exec.spin_once(1s);
  }
  row.intra_p50 = percentile(lat, 0.5);
  row.intra_p99 = percentile(lat, 0.99);

  // Across threads: the executor sleeps until the publish wakes it.
  std::atomic<int> got{0};
  std::vector<double> xlat;
  std::atomic<std::int64_t> start_ns{0};
  auto sub2 = node->create_subscription<Image>("/bench/intra_x", 1, [&](std::shared_ptr<const Image>) {
    xlat.push_back(static_cast<double>(Clock::now().time_since_epoch().count() - start_ns) * 1e-3);
    ++got;
  });
  auto pub2 = node->create_publisher<Image>("/bench/intra_x", 1);
  std::thread th([&] { exec.spin(); });
  for (int i = 0; i < iterations; ++i) {
    auto img = make_image_cdr(row.cdr_bytes);
    std::this_thread::sleep_for(200us);
    start_ns = Clock::now().time_since_epoch().count();
    pub2->publish(std::move(img));
    while (got <= i) std::this_thread::yield();
  }
  exec.cancel();
  th.join();
  row.intra_xthread_p50 = percentile(xlat, 0.5);
}

// Round trips through the echo process for `seconds` (at least 20, at most
// 100000), then two floods of `seconds` each (unbatched, batched) for the
// throughput at the echo. Returns {rtt p50, samples, MB/s batched and not}.
struct InterResult {
  double p50 = 0;
  std::size_t samples = 0;
  double mb_s = 0;            // batched, as ddsperf's publisher
  double unbatched_mb_s = 0;  // one sample per datagram
};
InterResult measure_inter(std::size_t cdr_bytes, mantis::Node& node, mantis::Executor& exec, double seconds) {
  auto pub = node.create_publisher<Image>("/bench/ping", pingpong_qos());
  std::atomic<int> got{0};
  auto sub = node.create_subscription<Image>("/bench/pong", pingpong_qos(),
                                             [&](std::shared_ptr<const Image>) { ++got; });
  if (!pub->wait_for_matched(1, 10s) || !sub->wait_for_matched(1, 10s)) {
    throw std::runtime_error("echo process did not match within 10 s");
  }
  std::vector<double> rtt;
  const auto t_end = Clock::now() + std::chrono::duration<double>(seconds);
  constexpr int kWarmup = 3;  // the first round trips of a new pair of endpoints are not timed
  for (int i = 0; i < 100000 && (rtt.size() < 20 || Clock::now() < t_end); ++i) {
    auto img = make_image_cdr(cdr_bytes);
    const int before = got;
    const auto t0 = Clock::now();
    pub->publish(std::move(img));
    const auto deadline = t0 + 2s;
    while (got == before && Clock::now() < deadline) exec.spin_once(100ms);
    if (got == before || i < kWarmup) continue;  // lost (not counted) or warm-up
    rtt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  InterResult r;
  r.p50 = percentile(rtt, 0.5);
  r.samples = rtt.size();

  // Two floods on the same topic: one sample per datagram, then batched as
  // ddsperf's publisher batches (PublisherOptions::batch_writes).
  auto flood = node.create_publisher<Image>("/bench/flood", mantis::QoS(16).reliable().keep_all());
  mantis::PublisherOptions batching;
  batching.batch_writes = true;
  auto flood_batched =
      node.create_publisher<Image>("/bench/flood", mantis::QoS(16).reliable().keep_all(), batching);
  auto done = node.create_publisher<std_msgs::msg::UInt64>("/bench/flood_done", mantis::QoS(2).reliable());
  std::atomic<std::uint64_t> rate{0};
  std::atomic<bool> have_rate{false};
  auto rate_sub = node.create_subscription<std_msgs::msg::UInt64>(
      "/bench/flood_rate", mantis::QoS(2).reliable(), [&](const std_msgs::msg::UInt64& m) {
        rate = m.data;
        have_rate = true;
      });
  flood->wait_for_matched(1, 10s);
  flood_batched->wait_for_matched(1, 10s);
  done->wait_for_matched(1, 10s);
  rate_sub->wait_for_matched(1, 10s);
  const std::shared_ptr<const Image> img = make_image_cdr(cdr_bytes);
  const auto flood_rate = [&](mantis::Publisher<Image>& flood_pub) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) flood_pub.publish(img);
    flood_pub.flush();
    std::this_thread::sleep_for(200ms);  // let the last samples arrive before asking for the rate
    have_rate = false;
    done->publish(std_msgs::msg::UInt64());
    const auto deadline = Clock::now() + 5s;
    while (!have_rate && Clock::now() < deadline) exec.spin_once(100ms);
    return have_rate ? static_cast<double>(rate.load()) / 1e6 : 0.0;
  };
  r.unbatched_mb_s = flood_rate(*flood);
  r.mb_s = flood_rate(*flood_batched);
  return r;
}

// Round trips with delivery on the middleware thread at both ends (SubscriptionOptions::
// deliver_on_middleware_thread), as ddsperf's listener mode: the pong's callback, on the
// middleware's receive thread, timestamps it and writes the next ping. {rtt p50, samples}.
InterResult measure_inter_listener(std::size_t cdr_bytes, mantis::Node& node, double seconds) {
  auto pub = node.create_publisher<Image>("/bench/ping_mw", pingpong_qos());
  constexpr std::size_t kWarmup = 3;
  constexpr std::size_t kMax = 100000;
  std::vector<double> rtt;
  rtt.reserve(kMax);
  std::mutex mutex;  // guards t0, rtt, stop, pongs
  Clock::time_point t0;
  bool stop = false;
  std::size_t pongs = 0;
  const auto send_locked = [&] {
    auto img = make_image_cdr(cdr_bytes);
    t0 = Clock::now();
    pub->publish(std::move(img));
  };
  mantis::SubscriptionOptions on_mw;
  on_mw.deliver_on_middleware_thread = true;
  auto sub = node.create_subscription<Image>(
      "/bench/pong_mw", pingpong_qos(),
      [&](std::shared_ptr<const Image>) {
        const auto now = Clock::now();
        std::lock_guard<std::mutex> lock(mutex);
        if (pongs++ >= kWarmup) rtt.push_back(std::chrono::duration<double, std::micro>(now - t0).count());
        if (!stop && rtt.size() < kMax) send_locked();
      },
      on_mw);
  if (!pub->wait_for_matched(1, 10s) || !sub->wait_for_matched(1, 10s)) {
    throw std::runtime_error("echo process did not match within 10 s (middleware-thread ping/pong)");
  }
  const auto t_end = Clock::now() + std::chrono::duration<double>(seconds);
  std::size_t last = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    send_locked();
  }
  // A ping or pong lost (keep_last 1 under load) ends the chain: after 2 s without progress
  // the main thread sends another.
  auto last_progress = Clock::now();
  for (;;) {
    std::this_thread::sleep_for(20ms);
    std::lock_guard<std::mutex> lock(mutex);
    if ((Clock::now() >= t_end && rtt.size() >= 20) || rtt.size() >= kMax) {
      stop = true;
      break;
    }
    if (pongs != last) {
      last = pongs;
      last_progress = Clock::now();
    } else if (Clock::now() - last_progress > 2s) {
      if (Clock::now() >= t_end + 10s) {
        stop = true;
        break;
      }
      send_locked();
      last_progress = Clock::now();
    }
  }
  sub.reset();  // returns once a delivery in progress is done
  InterResult r;
  r.p50 = percentile(rtt, 0.5);
  r.samples = rtt.size();
  return r;
}

// "50% 12.132us" / "50% 1.250ms" / "50% 1.2s" -> microseconds.
double parse_us(const std::string& token) {
  double val = std::atof(token.c_str());
  if (token.find("ms") != std::string::npos) {
    val *= 1e3;
  } else if (token.find("us") == std::string::npos && token.find("ns") == std::string::npos) {
    val *= 1e6;
  }
  return val;
}

struct PingResult {
  double rtt_p50 = 0;  // 2 x ddsperf's per-second 50% figures' median, weighted by their counts
  std::size_t roundtrips = 0;
};

// Median of `values` where values[i] stands for weights[i] samples.
double weighted_median(const std::vector<double>& values, const std::vector<std::size_t>& weights) {
  std::vector<std::pair<double, std::size_t>> vw;
  std::size_t total = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    vw.emplace_back(values[i], weights[i]);
    total += weights[i];
  }
  std::sort(vw.begin(), vw.end());
  std::size_t seen = 0;
  for (const auto& [v, w] : vw) {
    seen += w;
    if (2 * seen >= total) return v;
  }
  return 0.0;
}

// ddsperf ping/pong in `mode` ("listener" or "waitset") on both sides.
PingResult ddsperf_pingpong(std::size_t bytes, const std::string& mode, unsigned domain, double seconds,
                            const std::vector<std::string>& env) {
  const std::string d = std::to_string(domain);
  // ddsperf reports once per second; the first report also holds discovery
  // and start-up (our round trips start once matched), so it is left out: run
  // at least 3 s for two full reports after it.
  const int secs = std::max(3, static_cast<int>(seconds + 0.999) + 1);
  const std::string out_file = "/tmp/mantis_bench_ddsperf_ping_" + std::to_string(::getpid()) + ".txt";
  const pid_t pong = spawn({"ddsperf", "-i", d, "-D", std::to_string(secs + 4), "pong", mode}, nullptr, &env);
  const pid_t ping = spawn({"ddsperf", "-i", d, "-D", std::to_string(secs), "ping", "size",
                            std::to_string(bytes), mode},
                           out_file.c_str(), &env);
  wait_exit(ping);
  stop(pong);
  std::istringstream ls(read_file(out_file));
  // One line per second, each with the statistics of that second only; the
  // first is left out (start-up) and the others weighed by their counts.
  std::vector<double> halves;
  std::vector<std::size_t> counts;
  PingResult r;
  for (std::string line; std::getline(ls, line);) {
    const auto p = line.find("50% ");
    const auto c = line.find(" cnt ");
    if (line.find(" size ") == std::string::npos || p == std::string::npos || c == std::string::npos) continue;
    const std::string tail = line.substr(p + 4);
    halves.push_back(parse_us(tail.substr(0, tail.find(' '))));
    counts.push_back(std::strtoul(line.c_str() + c + 5, nullptr, 10));
  }
  if (halves.size() > 1) {
    halves.erase(halves.begin());
    counts.erase(counts.begin());
  }
  for (std::size_t c : counts) r.roundtrips += c;
  r.rtt_p50 = 2.0 * weighted_median(halves, counts);
  return r;
}

// ddsperf pub/sub throughput: median of the per-interval rates at the subscriber.
double ddsperf_throughput(std::size_t bytes, unsigned domain, double seconds, const std::vector<std::string>& env) {
  const std::string d = std::to_string(domain);
  const int secs = std::max(2, static_cast<int>(seconds + 0.999));
  const std::string tmp = "/tmp/mantis_bench_ddsperf_sub_" + std::to_string(::getpid()) + ".txt";
  const pid_t sub = spawn({"ddsperf", "-i", d, "-D", std::to_string(secs + 3), "sub"}, tmp.c_str(), &env);
  std::this_thread::sleep_for(500ms);
  const pid_t pub =
      spawn({"ddsperf", "-i", d, "-D", std::to_string(secs), "pub", "size", std::to_string(bytes)}, nullptr, &env);
  wait_exit(pub);
  stop(sub);
  std::istringstream ls(read_file(tmp));
  std::vector<double> rates;
  for (std::string l; std::getline(ls, l);) {
    if (l.find(" size ") == std::string::npos || l.find(" rate ") == std::string::npos) continue;
    const auto kS = l.find("kS/s", l.find(" rate "));
    if (kS == std::string::npos) continue;
    const double mbit = std::atof(l.c_str() + kS + 5);
    if (mbit > 0) rates.push_back(mbit / 8.0);  // Mb/s -> MB/s
  }
  return median(rates);
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Mantis runtime benchmark: intra-process publish-to-callback latency (zero-copy), "
      "inter-process round trip and throughput over UDP loopback through an echo process, and "
      "the same sizes through Cyclone DDS's ddsperf (ping/pong round trip in its listener and "
      "waitset modes, pub/sub rate) with the same Cyclone configuration, payload bytes and QoS."};
  std::string sizes_arg = "1K,64K,1M,4M,8M";
  bool json = false, echo = false, no_ddsperf = false;
  int iterations = 200;
  int repeat = 1;
  double seconds = 2.0;
  app.add_option("--sizes", sizes_arg, "message payload sizes (K/M suffixes): ddsperf's 'size', CDR = size + 4 bytes");
  app.add_option("--iterations", iterations, "intra-process latency samples per size")->check(CLI::PositiveNumber);
  app.add_option("--seconds", seconds,
                 "per size and repeat: inter-process round trips for this long, then a flood for this long; "
                 "each ddsperf run as long (at least 2 s)")
      ->check(CLI::PositiveNumber);
  app.add_option("--repeat", repeat,
                 "inter-process and ddsperf measurements per size, interleaved; the medians are reported")
      ->check(CLI::PositiveNumber);
  int spin_us = -1;
  app.add_option("--spin-us", spin_us,
                 "executor wait spin in both of our processes (MANTIS_EXECUTOR_SPIN_US; default: that "
                 "variable, else 0 = sleep at once)")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--depth", g_depth,
                 "keep_last depth of our ping/pong topics (1, ddsperf's, by default; ddsperf's own stays 1)")
      ->check(CLI::Range(1, 1000));
  app.add_flag("--json", json, "print one JSON object on stdout");
  app.add_flag("--no-ddsperf", no_ddsperf, "skip the ddsperf comparison");
  app.add_flag("--echo", echo, "internal: run as the echo process");
  CLI11_PARSE(app, argc, argv);

  if (spin_us >= 0) ::setenv("MANTIS_EXECUTOR_SPIN_US", std::to_string(spin_us).c_str(), 1);
  ::setenv("ROS_LOCALHOST_ONLY", "1", 0);
  if (std::getenv("ROS_DOMAIN_ID") == nullptr) {
    ::setenv("ROS_DOMAIN_ID", std::to_string(100 + ::getpid() % 100).c_str(), 1);
  }
  if (echo) return run_echo();

  std::vector<std::size_t> sizes;
  std::stringstream ss(sizes_arg);
  for (std::string s; std::getline(ss, s, ',');) sizes.push_back(parse_size(s));
  const unsigned domain = static_cast<unsigned>(std::atoi(std::getenv("ROS_DOMAIN_ID")));
  // The configuration our processes' Cyclone domains get, for ddsperf too.
  const std::string uri = mantis::rmw::cyclonedds_domain_config(mantis::rmw::localhost_only_from_environment());
  const std::vector<std::string> ddsperf_env = environment_with_uri(uri);
  const std::string rmw_name(mantis::rmw::load_middleware().name());

  char self[4096] = {0};
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw std::runtime_error("cannot find /proc/self/exe");
  const pid_t peer = spawn({self, "--echo", "--depth", std::to_string(g_depth)});

  std::vector<Row> rows;
  {
    auto ctx = mantis::Context::make();
    auto node = std::make_shared<mantis::Node>("bench_main", mantis::NodeOptions().context(ctx));
    mantis::SingleThreadedExecutor exec(ctx);
    exec.add_node(node);
    spin_us = static_cast<int>(exec.wait_spin().count());
    for (std::size_t bytes : sizes) {
      Row row;
      row.bytes = bytes;
      row.cdr_bytes = ddsperf_cdr_bytes(bytes);
      std::cerr << "size " << bytes << ": intra..." << std::flush;
      measure_intra(row, iterations);
      std::vector<double> p50, pl, mb, mbu, dl, dw, dmb;
      for (int r = 0; r < repeat; ++r) {
        std::cerr << " inter..." << std::flush;
        const InterResult ir = measure_inter(row.cdr_bytes, *node, exec, seconds);
        p50.push_back(ir.p50);
        mb.push_back(ir.mb_s);
        mbu.push_back(ir.unbatched_mb_s);
        row.inter_samples += ir.samples;
        const InterResult il = measure_inter_listener(row.cdr_bytes, *node, seconds);
        pl.push_back(il.p50);
        row.inter_listener_samples += il.samples;
        if (!no_ddsperf) {
          std::cerr << " ddsperf..." << std::flush;
          const PingResult l = ddsperf_pingpong(bytes, "listener", domain + 1, seconds, ddsperf_env);
          const PingResult w = ddsperf_pingpong(bytes, "waitset", domain + 1, seconds, ddsperf_env);
          dl.push_back(l.rtt_p50);
          dw.push_back(w.rtt_p50);
          row.ddsperf_samples += l.roundtrips;
          row.ddsperf_waitset_samples += w.roundtrips;
          dmb.push_back(ddsperf_throughput(bytes, domain + 1, seconds, ddsperf_env));
        }
      }
      row.inter_p50 = median(p50);
      row.inter_listener_p50 = median(pl);
      row.inter_mb_s = median(mb);
      row.inter_unbatched_mb_s = median(mbu);
      row.ddsperf_p50 = median(dl);
      row.ddsperf_waitset_p50 = median(dw);
      row.ddsperf_mb_s = median(dmb);
      std::cerr << " done\n";
      rows.push_back(row);
    }
  }
  stop(peer);

  if (json) {
    std::cout << "{\"sizes\": [";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      std::cout << (i ? ", " : "") << "{\"bytes\": " << r.bytes << ", \"cdr_bytes\": " << r.cdr_bytes
                << ", \"intra_p50_us\": " << r.intra_p50 << ", \"intra_p99_us\": " << r.intra_p99
                << ", \"intra_xthread_p50_us\": " << r.intra_xthread_p50
                << ", \"inter_p50_us\": " << r.inter_p50 << ", \"inter_mb_s\": " << r.inter_mb_s
                << ", \"inter_unbatched_mb_s\": " << r.inter_unbatched_mb_s
                << ", \"inter_roundtrips\": " << r.inter_samples
                << ", \"inter_listener_p50_us\": " << r.inter_listener_p50
                << ", \"inter_listener_roundtrips\": " << r.inter_listener_samples
                << ", \"inter_listener_vs_ddsperf\": " << ratio(r.inter_listener_p50, r.ddsperf_p50)
                << ", \"ddsperf_p50_us\": " << r.ddsperf_p50 << ", \"ddsperf_mb_s\": " << r.ddsperf_mb_s
                << ", \"ddsperf_roundtrips\": " << r.ddsperf_samples
                << ", \"ddsperf_waitset_p50_us\": " << r.ddsperf_waitset_p50
                << ", \"ddsperf_waitset_roundtrips\": " << r.ddsperf_waitset_samples
                << ", \"inter_vs_ddsperf\": " << ratio(r.inter_p50, r.ddsperf_p50)
                << ", \"inter_vs_ddsperf_waitset\": " << ratio(r.inter_p50, r.ddsperf_waitset_p50)
                << ", \"mb_s_vs_ddsperf\": " << ratio(r.inter_mb_s, r.ddsperf_mb_s) << "}";
    }
    std::cout << "], \"rmw\": \"" << rmw_name << "\", \"executor_spin_us\": " << spin_us
              << ", \"pingpong_depth\": " << g_depth
              << ", \"repeat\": " << repeat << ", \"seconds\": " << seconds
              << ", \"latency\": \"inter_p50_us and ddsperf_*p50_us are round-trip medians (ddsperf prints half "
                 "the round trip; doubled here); ddsperf_p50_us is ddsperf's default listener mode (pong "
                 "answered in Cyclone's receive thread), ddsperf_waitset_p50_us its waitset mode (a woken "
                 "thread answers, as an executor); inter_listener_p50_us: ours with both callbacks on the "
                 "middleware thread (SubscriptionOptions::deliver_on_middleware_thread), as ddsperf's "
                 "listener mode; same CDR size, reliable keep_last 1 volatile, same "
                 "CYCLONEDDS_URI\", \"throughput\": \"inter_mb_s: our publisher with batch_writes (ddsperf's "
                 "publisher batches too), inter_unbatched_mb_s: one sample per datagram; both counted in the "
                 "receiving process on its middleware thread, as ddsperf's listener-mode sub\", \"cyclonedds_uri\": \""
              << json_escape(uri) << "\"}\n";
    return 0;
  }
  std::printf("rmw %s, executor wait spin %d us, ping/pong keep_last %d (ddsperf: 1); round trips "
              "(ddsperf's half-RTT doubled); same Cyclone config and CDR size\n",
              rmw_name.c_str(), spin_us, g_depth);
  std::printf("%9s %9s %9s %9s %10s %10s %11s %11s %7s %7s %10s %9s %9s %6s\n", "bytes", "intra p50",
              "intra p99", "intra-xthr", "inter RTT", "inter-L", "ddsperf-L", "ddsperf-W", "L/L", "W/W",
              "unbat MB/s", "inter MB/s", "ddsp MB/s", "x MB/s");
  for (const Row& r : rows) {
    std::printf("%9zu %9.2f %9.2f %10.2f %10.1f %10.1f %11.1f %11.1f %7.2f %7.2f %10.1f %9.1f %9.1f %6.2f\n",
                r.bytes, r.intra_p50, r.intra_p99, r.intra_xthread_p50, r.inter_p50, r.inter_listener_p50,
                r.ddsperf_p50, r.ddsperf_waitset_p50, ratio(r.inter_listener_p50, r.ddsperf_p50),
                ratio(r.inter_p50, r.ddsperf_waitset_p50), r.inter_unbatched_mb_s, r.inter_mb_s, r.ddsperf_mb_s,
                ratio(r.inter_mb_s, r.ddsperf_mb_s));
  }
  std::printf("(us; inter RTT: executor delivery; inter-L: delivery on the middleware thread at both ends; "
              "ddsperf-L: its listener mode (default), ddsperf-W: waitset mode; L/L = inter-L / ddsperf-L, "
              "W/W = inter RTT / ddsperf-W; MB/s at the receiver: unbat = one sample per datagram, inter = "
              "batched as ddsperf's publisher, x = inter / ddsp)\n");
  return 0;
}
