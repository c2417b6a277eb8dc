// mantis-bench-runtime: publish-to-callback latency inside a process
// (zero-copy), round-trip latency and throughput between two processes over
// UDP loopback, and the same sizes through Cyclone DDS's own ddsperf.
//
//   mantis-bench-runtime [--sizes 1K,64K,1M,4M,8M] [--seconds 2] [--json]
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
#include <iostream>
#include <sstream>
#include <thread>

#include "mantis_runtime/mantis.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "std_msgs/msg/u_int64.hpp"

extern char** environ;

using namespace std::chrono_literals;
using Image = sensor_msgs::msg::Image;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kCycloneLoopback =
    "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\" "
    "multicast=\"true\"/></Interfaces><MaxMessageSize>65000B</MaxMessageSize><FragmentSize>62000B"
    "</FragmentSize></General><Internal><SocketReceiveBufferSize min=\"default\" max=\"16MiB\"/>"
    "</Internal></Domain></CycloneDDS>";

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

std::unique_ptr<Image> make_image(std::size_t bytes) {
  auto img = std::make_unique<Image>();
  img->height = 1;
  img->width = static_cast<std::uint32_t>(bytes);
  img->encoding = "mono8";
  img->step = static_cast<std::uint32_t>(bytes);
  img->data.assign(bytes, 0x5a);
  return img;
}

pid_t spawn(const std::vector<std::string>& args, const char* stdout_file = nullptr) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, stdout_file ? stdout_file : "/dev/null",
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  if (posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) {
    throw std::runtime_error("cannot start " + args[0]);
  }
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

void stop(pid_t pid) {
  if (pid <= 0) return;
  ::kill(pid, SIGTERM);
  int st = 0;
  ::waitpid(pid, &st, 0);
}

std::string run_capture(const std::string& cmd) {
  std::string out;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (f == nullptr) return out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), f) != nullptr) out += buf.data();
  ::pclose(f);
  return out;
}

// ---------------------------------------------------------------- peer modes

// Echo: /bench/ping -> /bench/pong (Image, zero-copy pass-through).
int run_echo() {
  auto ctx = mantis::init(0, nullptr);
  auto node = std::make_shared<mantis::Node>("bench_echo");
  auto pong = node->create_publisher<Image>("/bench/pong", mantis::QoS(2).reliable());
  auto ping = node->create_subscription<Image>(
      "/bench/ping", mantis::QoS(2).reliable(),
      [&](std::unique_ptr<Image> m) { pong->publish(std::move(m)); });
  // Throughput sink: reports bytes/s measured between first and last sample.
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
      });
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
  std::size_t bytes = 0;
  double intra_p50 = 0, intra_p99 = 0, intra_xthread_p50 = 0;
  double inter_p50 = 0, inter_mb_s = 0;
  double ddsperf_p50 = 0, ddsperf_mb_s = 0;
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
    auto img = make_image(row.bytes);
    t0 = Clock::now();
    pub->publish(std::move(img));
    exec.spin_once(1s);
  }
  row.intra_p50 = percentile(lat, 0.5);
  row.intra_p99 = percentile(lat, 0.99);

  // Across threads: the executor sleeps on its condition variable.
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
    auto img = make_image(row.bytes);
    std::this_thread::sleep_for(200us);
    start_ns = Clock::now().time_since_epoch().count();
    pub2->publish(std::move(img));
    while (got <= i) std::this_thread::yield();
  }
  exec.cancel();
  th.join();
  row.intra_xthread_p50 = percentile(xlat, 0.5);
}

void measure_inter(Row& row, mantis::Node& node, mantis::Executor& exec, int iterations, double seconds) {
  auto pub = node.create_publisher<Image>("/bench/ping", mantis::QoS(2).reliable());
  std::atomic<int> got{0};
  auto sub = node.create_subscription<Image>("/bench/pong", mantis::QoS(2).reliable(),
                                             [&](std::shared_ptr<const Image>) { ++got; });
  if (!pub->wait_for_matched(1, 10s) || !sub->wait_for_matched(1, 10s)) {
    throw std::runtime_error("echo process did not match within 10 s");
  }
  std::vector<double> rtt;
  for (int i = 0; i < iterations; ++i) {
    auto img = make_image(row.bytes);
    const int before = got;
    const auto t0 = Clock::now();
    pub->publish(std::move(img));
    const auto deadline = t0 + 2s;
    while (got == before && Clock::now() < deadline) exec.spin_once(100ms);
    if (got == before) continue;  // lost: not counted
    rtt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  row.inter_p50 = percentile(rtt, 0.5);

  auto flood = node.create_publisher<Image>("/bench/flood", mantis::QoS(16).reliable().keep_all());
  auto done = node.create_publisher<std_msgs::msg::UInt64>("/bench/flood_done", mantis::QoS(2).reliable());
  std::atomic<std::uint64_t> rate{0};
  std::atomic<bool> have_rate{false};
  auto rate_sub = node.create_subscription<std_msgs::msg::UInt64>(
      "/bench/flood_rate", mantis::QoS(2).reliable(), [&](const std_msgs::msg::UInt64& m) {
        rate = m.data;
        have_rate = true;
      });
  flood->wait_for_matched(1, 10s);
  done->wait_for_matched(1, 10s);
  rate_sub->wait_for_matched(1, 10s);
  const std::shared_ptr<const Image> img = make_image(row.bytes);
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) flood->publish(img);
  std::this_thread::sleep_for(200ms);  // let the last samples arrive before asking for the rate
  done->publish(std_msgs::msg::UInt64());
  const auto deadline = Clock::now() + 5s;
  while (!have_rate && Clock::now() < deadline) exec.spin_once(100ms);
  row.inter_mb_s = static_cast<double>(rate.load()) / 1e6;
}

void measure_ddsperf(Row& row, unsigned domain, double seconds) {
  const std::string d = std::to_string(domain);
  // ddsperf reports once per second: run at least 2 s to get one full report.
  const std::string secs = std::to_string(std::max(2, static_cast<int>(seconds + 0.999)));
  // ping/pong: 50% round-trip latency of the last report line.
  pid_t pong = spawn({"ddsperf", "-i", d, "-D", std::to_string(static_cast<int>(seconds) + 4), "pong"});
  const std::string out = run_capture("ddsperf -i " + d + " -D " + secs + " ping size " +
                                      std::to_string(row.bytes) + " 2>/dev/null");
  stop(pong);
  std::istringstream ls(out);
  std::string line;
  while (std::getline(ls, line)) {
    if (line.find(" size ") != std::string::npos && line.find("50% ") != std::string::npos) {
      // "50% 12.132us" / "50% 1.250ms" / "50% 1.2s"
      const std::string tail = line.substr(line.find("50% ") + 4);
      const std::string token = tail.substr(0, tail.find(' '));
      double val = std::atof(token.c_str());
      if (token.find("ms") != std::string::npos) {
        val *= 1e3;
      } else if (token.find("us") == std::string::npos && token.find("ns") == std::string::npos) {
        val *= 1e6;
      }
      row.ddsperf_p50 = val;
    }
  }
  // pub/sub throughput: median of the per-interval rates at the subscriber.
  const std::string tmp = "/tmp/mantis_bench_ddsperf_sub_" + std::to_string(::getpid()) + ".txt";
  pid_t sub = spawn({"ddsperf", "-i", d, "-D", std::to_string(static_cast<int>(seconds) + 3), "sub"}, tmp.c_str());
  std::this_thread::sleep_for(500ms);
  (void)run_capture("ddsperf -i " + d + " -D " + secs + " pub size " + std::to_string(row.bytes) +
                    " 2>/dev/null");
  stop(sub);
  std::FILE* f = std::fopen(tmp.c_str(), "r");
  std::vector<double> rates;
  if (f != nullptr) {
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), f) != nullptr) {
      const std::string l = buf.data();
      if (l.find(" size ") == std::string::npos || l.find(" rate ") == std::string::npos) continue;
      const auto kS = l.find("kS/s", l.find(" rate "));
      if (kS == std::string::npos) continue;
      const double mbit = std::atof(l.c_str() + kS + 5);
      if (mbit > 0) rates.push_back(mbit / 8.0);  // Mb/s -> MB/s
    }
    std::fclose(f);
    std::remove(tmp.c_str());
  }
  row.ddsperf_mb_s = percentile(rates, 0.5);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Mantis runtime benchmark: intra-process publish-to-callback latency (zero-copy), "
      "inter-process round trip and throughput over UDP loopback through an echo process, and "
      "the same sizes through Cyclone DDS's ddsperf (ping/pong round trip, pub/sub rate)."};
  std::string sizes_arg = "1K,64K,1M,4M,8M";
  bool json = false, echo = false, no_ddsperf = false;
  int iterations = 200;
  double seconds = 2.0;
  app.add_option("--sizes", sizes_arg, "message payload sizes (K/M suffixes)");
  app.add_option("--iterations", iterations, "latency samples per size")->check(CLI::PositiveNumber);
  app.add_option("--seconds", seconds, "throughput duration per size")->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "print one JSON object on stdout");
  app.add_flag("--no-ddsperf", no_ddsperf, "skip the ddsperf comparison");
  app.add_flag("--echo", echo, "internal: run as the echo process");
  CLI11_PARSE(app, argc, argv);

  ::setenv("ROS_LOCALHOST_ONLY", "1", 0);
  if (std::getenv("ROS_DOMAIN_ID") == nullptr) {
    ::setenv("ROS_DOMAIN_ID", std::to_string(100 + ::getpid() % 100).c_str(), 1);
  }
  if (echo) return run_echo();

  std::vector<std::size_t> sizes;
  std::stringstream ss(sizes_arg);
  for (std::string s; std::getline(ss, s, ',');) sizes.push_back(parse_size(s));
  const unsigned domain = static_cast<unsigned>(std::atoi(std::getenv("ROS_DOMAIN_ID")));

  char self[4096] = {0};
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) throw std::runtime_error("cannot find /proc/self/exe");
  const pid_t peer = spawn({self, "--echo"});

  std::vector<Row> rows;
  {
    auto ctx = mantis::Context::make();
    auto node = std::make_shared<mantis::Node>("bench_main", mantis::NodeOptions().context(ctx));
    mantis::SingleThreadedExecutor exec(ctx);
    exec.add_node(node);
    for (std::size_t bytes : sizes) {
      Row row;
      row.bytes = bytes;
      std::cerr << "size " << bytes << ": intra..." << std::flush;
      measure_intra(row, iterations);
      std::cerr << " inter..." << std::flush;
      measure_inter(row, *node, exec, std::max(20, iterations / 4), seconds);
      if (!no_ddsperf) {
        std::cerr << " ddsperf..." << std::flush;
        ::setenv("CYCLONEDDS_URI", kCycloneLoopback, 1);
        measure_ddsperf(row, domain + 1, seconds);
      }
      std::cerr << " done\n";
      rows.push_back(row);
    }
  }
  stop(peer);

  if (json) {
    std::cout << "{\"sizes\": [";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      std::cout << (i ? ", " : "") << "{\"bytes\": " << r.bytes << ", \"intra_p50_us\": " << r.intra_p50
                << ", \"intra_p99_us\": " << r.intra_p99
                << ", \"intra_xthread_p50_us\": " << r.intra_xthread_p50
                << ", \"inter_p50_us\": " << r.inter_p50 << ", \"inter_mb_s\": " << r.inter_mb_s
                << ", \"ddsperf_p50_us\": " << r.ddsperf_p50 << ", \"ddsperf_mb_s\": " << r.ddsperf_mb_s
                << "}";
    }
    std::cout << "], \"latency\": \"inter and ddsperf p50 are round trips\"}\n";
    return 0;
  }
  std::printf("%10s %12s %12s %14s %14s %14s %12s %12s %10s %10s\n", "bytes", "intra p50us",
              "intra p99us", "intra-xthr p50", "inter RTT p50", "ddsperf RTT", "inter MB/s",
              "ddsperf MB/s", "RTT ratio", "MB/s ratio");
  for (const Row& r : rows) {
    std::printf("%10zu %12.2f %12.2f %14.2f %14.1f %14.1f %12.1f %12.1f %10.2f %10.2f\n", r.bytes,
                r.intra_p50, r.intra_p99, r.intra_xthread_p50, r.inter_p50, r.ddsperf_p50,
                r.inter_mb_s, r.ddsperf_mb_s, r.ddsperf_p50 > 0 ? r.inter_p50 / r.ddsperf_p50 : 0.0,
                r.ddsperf_mb_s > 0 ? r.inter_mb_s / r.ddsperf_mb_s : 0.0);
  }
  return 0;
}
