// mantis-bench-bag: bag write/read throughput for large messages, next to a raw sequential
// write of the same bytes to the same folder in the same run.
#include <fcntl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "mantis_bag/bag_reader.hpp"
#include "mantis_bag/bag_writer.hpp"
#include "mantis_bag/player.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/node.hpp"

namespace
{

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Seeded "camera-like" payloads: smooth gradients plus sparse noise, so compressors have work
// to do (lz4 about 2:1, zstd about 4:1 on these).
std::vector<std::vector<std::byte>> make_payloads(std::size_t size, std::size_t count, unsigned seed)
{
  std::mt19937 rng(seed);
  std::vector<std::vector<std::byte>> out(count, std::vector<std::byte>(size));
  for (std::size_t k = 0; k < count; ++k) {
    auto & p = out[k];
    p[0] = std::byte{0};
    p[1] = std::byte{1};
    p[2] = std::byte{0};
    p[3] = std::byte{0};
    for (std::size_t i = 4; i < size; ++i) {
      // Sensor noise on about one byte in eight.
      unsigned noise = (rng() & 0x7) == 0 ? static_cast<unsigned>(rng() & 0x7) : 0u;
      p[i] = static_cast<std::byte>(((i / 1024 + i % 1024 / 4 + k * 13) & 0xF8) | noise);
    }
  }
  return out;
}

void sync_file(const std::filesystem::path & p)
{
  int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

double raw_write(
  const std::filesystem::path & file, const std::vector<std::vector<std::byte>> & payloads,
  std::size_t count, bool fsync_at_end)
{
  auto t0 = Clock::now();
  int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {throw std::runtime_error(file.string() + ": " + std::strerror(errno));}
  for (std::size_t i = 0; i < count; ++i) {
    const auto & p = payloads[i % payloads.size()];
    std::size_t done = 0;
    while (done < p.size()) {
      ssize_t n = ::write(fd, p.data() + done, p.size() - done);
      if (n <= 0) {throw std::runtime_error(file.string() + ": write failed");}
      done += static_cast<std::size_t>(n);
    }
  }
  if (fsync_at_end) {::fsync(fd);}
  ::close(fd);
  return seconds_since(t0);
}

struct Result
{
  std::string compression;
  double write_mb_s = 0;
  double read_mb_s = 0;
  double ratio_to_raw = 0;
  std::uint64_t file_bytes = 0;
};

}  // namespace

struct Jitter
{
  std::size_t messages = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
};

/// Plays a synthetic bag (std_msgs/String every `period_ms`) on a loopback context and returns
/// the player's send-time lateness against the schedule.
Jitter playback_jitter(const std::filesystem::path & bag_dir, std::size_t n, double period_ms)
{
  std::filesystem::remove_all(bag_dir);
  {
    mantis_bag::BagWriter bag;
    mantis_bag::BagWriterOptions o;
    o.uri = bag_dir;
    bag.open(o);
    auto topic = bag.create_topic({"/bench/chatter", "std_msgs/msg/String", "cdr", {}, "",
        "string data", "ros2msg"});
    const std::string text(59, 'x');
    std::vector<std::byte> cdr = {std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0},
      std::byte{60}, std::byte{0}, std::byte{0}, std::byte{0}};
    for (char c : text) {cdr.push_back(static_cast<std::byte>(c));}
    cdr.push_back(std::byte{0});
    for (std::size_t i = 0; i < n; ++i) {
      const auto t = 1'700'000'000'000'000'000ULL +
        static_cast<std::uint64_t>(static_cast<double>(i) * period_ms * 1e6);
      if (auto st = bag.write(topic, cdr, t, t); !st) {
        throw std::runtime_error("playback bag: " + st.message());
      }
    }
    bag.close();
  }
  mantis::InitOptions io;
  io.domain_id = 200 + static_cast<std::uint32_t>(getpid()) % 30;
  io.localhost_only = true;
  io.install_signal_handlers = false;
  auto context = mantis::Context::make({"mantis-bench-bag"}, io);
  auto node = std::make_shared<mantis::Node>("bench_player", mantis::NodeOptions().context(context)
      .enable_rosout(false).start_parameter_event_publisher(false)
      .start_parameter_services(false));
  mantis_bag::PlayerOptions po;
  po.uri = bag_dir;
  po.progress = [](const std::string &) {};
  mantis_bag::Player player(node, po);
  auto stats = player.play();
  std::filesystem::remove_all(bag_dir);
  auto & l = stats.lateness_ns;
  std::sort(l.begin(), l.end());
  Jitter j;
  j.messages = l.size();
  if (!l.empty()) {
    j.p50_us = static_cast<double>(l[l.size() / 2]) / 1e3;
    j.p99_us = static_cast<double>(l[static_cast<std::size_t>(0.99 * static_cast<double>(l.size() - 1))]) / 1e3;
    j.max_us = static_cast<double>(l.back()) / 1e3;
  }
  return j;
}

int main(int argc, char ** argv)
{
  CLI::App app{"mantis-bench-bag: MCAP bag write and read throughput (MB/s) for large messages, "
    "for chunk compression none, lz4 and zstd, next to a raw sequential write of the same bytes "
    "to the same folder."};
  bool json = false;
  std::string dir = (std::filesystem::temp_directory_path() / "mantis-bench-bag").string();
  std::size_t message_size = 1 << 20;
  std::size_t total_mb = 512;
  bool fsync_at_end = false;
  int repeats = 3;
  unsigned seed = 1;
  app.add_flag("--json", json, "print exactly one JSON object on stdout");
  app.add_option("--dir", dir, "folder to write into (removed afterwards)");
  app.add_option("--message-size", message_size, "payload bytes per message")->check(CLI::Range(16, 1 << 28));
  app.add_option("--total-mb", total_mb, "MiB written per run")->check(CLI::Range(1, 65536));
  app.add_option("--repeats", repeats, "runs per measurement (best is reported)")->check(CLI::Range(1, 50));
  app.add_flag("--fsync", fsync_at_end, "fsync each file before stopping the clock");
  app.add_option("--seed", seed, "payload generator seed");
  std::size_t playback_messages = 500;
  double playback_period_ms = 2.0;
  app.add_option("--playback-messages", playback_messages,
      "messages of the playback-jitter run (0: skip it)");
  app.add_option("--playback-period-ms", playback_period_ms, "message spacing of that run")
  ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  const std::filesystem::path root(dir);
  std::filesystem::create_directories(root);
  const std::size_t count = std::max<std::size_t>(1, (total_mb << 20) / message_size);
  const double mb = static_cast<double>(count * message_size) / 1e6;
  auto payloads = make_payloads(message_size, 8, seed);

  double raw_best = 1e30;
  for (int r = 0; r < repeats; ++r) {
    raw_best = std::min(raw_best, raw_write(root / "raw.bin", payloads, count, fsync_at_end));
    std::filesystem::remove(root / "raw.bin");
  }
  const double raw_mb_s = mb / raw_best;

  std::vector<std::shared_ptr<const std::vector<std::byte>>> shared;
  for (const auto & p : payloads) {shared.push_back(std::make_shared<const std::vector<std::byte>>(p));}

  struct Case
  {
    mantis_bag::Compression compression;
    bool shared_buffers;
    const char * name;
  };
  const Case cases[] = {
    {mantis_bag::Compression::kNone, false, "none"},
    {mantis_bag::Compression::kNone, true, "none-shared"},
    {mantis_bag::Compression::kLz4, false, "lz4"},
    {mantis_bag::Compression::kZstd, false, "zstd"}};
  std::vector<Result> results;
  for (const Case & cs : cases) {
    const auto comp = cs.compression;
    Result res;
    res.compression = cs.name;
    const auto bag_dir = root / ("bag_" + res.compression);
    double best_w = 1e30;
    double best_r = 1e30;
    for (int r = 0; r < repeats; ++r) {
      std::cerr << "writing " << res.compression << " run " << r + 1 << "/" << repeats << "\n";
      // Removing the previous run's files is not part of the measurement (as for raw).
      std::filesystem::remove_all(bag_dir);
      auto t0 = Clock::now();
      mantis_bag::BagWriter bag;
      mantis_bag::BagWriterOptions o;
      o.uri = bag_dir;
      o.compression = comp;
      bag.open(o);
      auto topic = bag.create_topic({"/camera/image_raw", "sensor_msgs/msg/Image", "cdr", {},
          "", "uint8[] data", "ros2msg"});
      for (std::size_t i = 0; i < count; ++i) {
        std::uint64_t t = 1'700'000'000'000'000'000ULL + i * 33'000'000ULL;
        auto st = cs.shared_buffers ? bag.write(topic, shared[i % shared.size()], t, t - 1000) :
          bag.write(topic, payloads[i % payloads.size()], t, t - 1000);
        if (!st) {
          std::cerr << "write failed: " << st.message() << "\n";
          return 1;
        }
      }
      bag.close();
      if (fsync_at_end) {
        for (const auto & f : bag.metadata().relative_file_paths) {sync_file(bag_dir / f);}
      }
      best_w = std::min(best_w, seconds_since(t0));

      auto t1 = Clock::now();
      mantis_bag::BagReader reader;
      reader.open(bag_dir);
      auto cur = reader.messages();
      mantis_bag::MessageView m;
      std::uint64_t bytes = 0;
      std::uint64_t check = 0;
      while (true) {
        auto st = cur.next(&m);
        if (st.code() == mantis_bag::Status::Code::kEndOfData) {break;}
        if (!st) {
          std::cerr << "read failed: " << st.message() << "\n";
          return 1;
        }
        bytes += m.data.size();
        check += static_cast<std::uint64_t>(m.data[m.data.size() / 2]);
      }
      best_r = std::min(best_r, seconds_since(t1));
      if (bytes != count * message_size) {
        std::cerr << "read back " << bytes << " bytes, expected " << count * message_size << "\n";
        return 1;
      }
      res.file_bytes = 0;
      for (const auto & f : reader.files()) {res.file_bytes += std::filesystem::file_size(f);}
      (void)check;
    }
    res.write_mb_s = mb / best_w;
    res.read_mb_s = mb / best_r;
    res.ratio_to_raw = res.write_mb_s / raw_mb_s;
    std::filesystem::remove_all(bag_dir);
    results.push_back(res);
  }
  Jitter jitter;
  if (playback_messages > 0) {
    std::cerr << "playback jitter: " << playback_messages << " messages every "
              << playback_period_ms << " ms\n";
    jitter = playback_jitter(root / "bag_playback", playback_messages, playback_period_ms);
  }
  std::error_code ec;
  std::filesystem::remove(root, ec);

  if (json) {
    std::printf("{\"message_size\":%zu,\"messages\":%zu,\"payload_mb\":%.1f,\"fsync\":%s,"
      "\"raw_write_mb_s\":%.1f,\"results\":[", message_size, count, mb,
      fsync_at_end ? "true" : "false", raw_mb_s);
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto & r = results[i];
      std::printf("%s{\"compression\":\"%s\",\"write_mb_s\":%.1f,\"read_mb_s\":%.1f,"
        "\"write_ratio_to_raw\":%.3f,\"file_bytes\":%" PRIu64 "}", i ? "," : "",
        r.compression.c_str(), r.write_mb_s, r.read_mb_s, r.ratio_to_raw, r.file_bytes);
    }
    std::printf("],\"playback\":{\"messages\":%zu,\"period_ms\":%.3f,\"lateness_p50_us\":%.1f,"
      "\"lateness_p99_us\":%.1f,\"lateness_max_us\":%.1f}}\n", jitter.messages,
      playback_period_ms, jitter.p50_us, jitter.p99_us, jitter.max_us);
  } else {
    std::printf("mantis-bench-bag: %zu messages x %zu bytes (%.1f MB), best of %d, dir %s%s\n",
      count, message_size, mb, repeats, dir.c_str(), fsync_at_end ? ", fsync" : "");
    std::printf("%-12s %12s %12s %10s %14s\n", "compression", "write MB/s", "read MB/s",
      "vs raw", "file bytes");
    std::printf("%-12s %12.1f %12s %10s %14s\n", "raw write", raw_mb_s, "-", "1.000", "-");
    for (const auto & r : results) {
      std::printf("%-12s %12.1f %12.1f %10.3f %14" PRIu64 "\n", r.compression.c_str(),
        r.write_mb_s, r.read_mb_s, r.ratio_to_raw, r.file_bytes);
    }
    if (jitter.messages > 0) {
      std::printf("playback: %zu messages every %.3f ms, send lateness vs schedule: "
        "p50 %.1f us, p99 %.1f us, max %.1f us\n", jitter.messages, playback_period_ms,
        jitter.p50_us, jitter.p99_us, jitter.max_us);
    }
  }
  return 0;
}
