#include "mantis_runtime/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

namespace mantis {
namespace {

struct LevelTable {
  std::mutex mutex;
  std::unordered_map<std::string, LogSeverity> levels;
  std::atomic<LogSeverity> default_level{LogSeverity::info};
  std::atomic<bool> any_specific{false};
  LevelTable() {
    if (const char* env = std::getenv("MANTIS_LOG_LEVEL"); env != nullptr && *env != '\0') {
      try {
        default_level = log_severity_from_string(env);
      } catch (const std::invalid_argument&) {
        // an unreadable level keeps the default; reported once on first log
      }
    }
  }
};
LevelTable& levels() {
  static LevelTable table;
  return table;
}

spdlog::logger& console() {
  static std::shared_ptr<spdlog::logger> logger = [] {
    auto l = std::make_shared<spdlog::logger>(
        "mantis", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
    l->set_pattern("[%^%l%$] [%E.%f] %v");
    l->set_level(spdlog::level::trace);
    return l;
  }();
  return *logger;
}

spdlog::level::level_enum to_spd(LogSeverity s) {
  switch (s) {
    case LogSeverity::debug: return spdlog::level::debug;
    case LogSeverity::info: return spdlog::level::info;
    case LogSeverity::warn: return spdlog::level::warn;
    case LogSeverity::error: return spdlog::level::err;
    case LogSeverity::fatal: return spdlog::level::critical;
  }
  return spdlog::level::info;
}

}  // namespace

const char* to_string(LogSeverity s) {
  switch (s) {
    case LogSeverity::debug: return "debug";
    case LogSeverity::info: return "info";
    case LogSeverity::warn: return "warn";
    case LogSeverity::error: return "error";
    case LogSeverity::fatal: return "fatal";
  }
  return "?";
}

LogSeverity log_severity_from_string(std::string_view s) {
  std::string l(s);
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
  if (l == "debug") return LogSeverity::debug;
  if (l == "info") return LogSeverity::info;
  if (l == "warn" || l == "warning") return LogSeverity::warn;
  if (l == "error") return LogSeverity::error;
  if (l == "fatal") return LogSeverity::fatal;
  throw std::invalid_argument("unknown log level '" + std::string(s) +
                              "' (expected debug, info, warn, error or fatal)");
}

void set_default_log_level(LogSeverity s) { levels().default_level = s; }
LogSeverity default_log_level() { return levels().default_level; }
Logger get_logger(const std::string& name) { return Logger(name); }

Logger::Logger(std::string name, std::shared_ptr<detail::LogSink> sink)
    : name_(std::move(name)), sink_(std::move(sink)) {}

Logger Logger::get_child(const std::string& suffix) const { return Logger(name_ + "." + suffix, sink_); }

bool Logger::enabled(LogSeverity s) const {
  LevelTable& t = levels();
  if (t.any_specific.load(std::memory_order_relaxed)) {
    std::lock_guard lock(t.mutex);
    if (auto it = t.levels.find(name_); it != t.levels.end()) return s >= it->second;
  }
  return s >= t.default_level.load(std::memory_order_relaxed);
}

void Logger::set_level(LogSeverity s) const {
  LevelTable& t = levels();
  std::lock_guard lock(t.mutex);
  t.levels[name_] = s;
  t.any_specific = true;
}

void Logger::log(LogSeverity severity, std::string_view message, const char* file,
                 const char* function, int line) const {
  console().log(to_spd(severity), "[{}]: {}", name_, message);
  if (sink_) {
    // A sink that logs itself would recurse; records from inside a sink are console-only.
    static thread_local bool in_sink = false;
    if (!in_sink) {
      in_sink = true;
      try {
        sink_->write(severity, name_, message, file, function, line);
      } catch (const std::exception& e) {
        console().log(spdlog::level::err, "[{}]: /rosout publish failed: {}", name_, e.what());
      }
      in_sink = false;
    }
  }
}

}  // namespace mantis
