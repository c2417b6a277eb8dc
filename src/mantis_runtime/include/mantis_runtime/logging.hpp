// Logging: spdlog-backed named loggers with ROS severities; records of a
// node's logger are also published on /rosout (rcl_interfaces/msg/Log).
//
//   MANTIS_INFO(node.get_logger(), "got {} points", n);
//   MANTIS_WARN_THROTTLE(logger, 1000, "queue full ({} dropped)", dropped);  // at most once per 1000 ms
//   MANTIS_ERROR_ONCE(logger, "calibration missing");
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <fmt/format.h>

namespace mantis {

/// ROS severities (rcl_interfaces/msg/Log levels).
enum class LogSeverity : std::uint8_t { debug = 10, info = 20, warn = 30, error = 40, fatal = 50 };
const char* to_string(LogSeverity s);
/// "debug", "info", "warn", "error", "fatal" (case-insensitive); throws std::invalid_argument.
LogSeverity log_severity_from_string(std::string_view s);

namespace detail {
/// Receives every record of a logger that has it (the node's /rosout publisher).
class LogSink {
 public:
  virtual ~LogSink() = default;
  virtual void write(LogSeverity severity, const std::string& logger_name, std::string_view message,
                     const char* file, const char* function, int line) = 0;
};
}  // namespace detail

/// A named logger. Cheap to copy. Records go to the console (spdlog) and to
/// the sink of the node that created it.
class Logger {
 public:
  explicit Logger(std::string name = "mantis", std::shared_ptr<detail::LogSink> sink = nullptr);

  const std::string& get_name() const { return name_; }
  /// "parent.child", same sink.
  Logger get_child(const std::string& suffix) const;
  bool enabled(LogSeverity s) const;
  /// Level for this logger name (default: the global level).
  void set_level(LogSeverity s) const;
  void log(LogSeverity severity, std::string_view message, const char* file, const char* function,
           int line) const;

 private:
  std::string name_;
  std::shared_ptr<detail::LogSink> sink_;
};

/// Global level for all loggers without their own (default info; MANTIS_LOG_LEVEL env).
void set_default_log_level(LogSeverity s);
LogSeverity default_log_level();
/// Logger for code without a node.
Logger get_logger(const std::string& name);

namespace detail {
inline bool throttle_pass(std::atomic<std::int64_t>& last_ns, std::int64_t period_ms) {
  const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::steady_clock::now().time_since_epoch())
                               .count();
  std::int64_t prev = last_ns.load(std::memory_order_relaxed);
  if (prev != 0 && now - prev < period_ms * 1'000'000) return false;
  return last_ns.compare_exchange_strong(prev, now);
}
}  // namespace detail

}  // namespace mantis

#define MANTIS_LOG(logger, severity, ...)                                               \
  do {                                                                                  \
    const ::mantis::Logger& mantis_log_l_ = (logger);                                   \
    if (mantis_log_l_.enabled(severity)) {                                              \
      mantis_log_l_.log(severity, ::fmt::format(__VA_ARGS__), __FILE__, __func__, __LINE__); \
    }                                                                                   \
  } while (0)

#define MANTIS_LOG_ONCE(logger, severity, ...)                                \
  do {                                                                        \
    static std::atomic<bool> mantis_log_once_{false};                         \
    if (!mantis_log_once_.exchange(true)) MANTIS_LOG(logger, severity, __VA_ARGS__); \
  } while (0)

#define MANTIS_LOG_THROTTLE(logger, severity, period_ms, ...)                          \
  do {                                                                                 \
    static std::atomic<std::int64_t> mantis_log_last_{0};                              \
    if (::mantis::detail::throttle_pass(mantis_log_last_, (period_ms)))                \
      MANTIS_LOG(logger, severity, __VA_ARGS__);                                       \
  } while (0)

#define MANTIS_DEBUG(logger, ...) MANTIS_LOG(logger, ::mantis::LogSeverity::debug, __VA_ARGS__)
#define MANTIS_INFO(logger, ...) MANTIS_LOG(logger, ::mantis::LogSeverity::info, __VA_ARGS__)
#define MANTIS_WARN(logger, ...) MANTIS_LOG(logger, ::mantis::LogSeverity::warn, __VA_ARGS__)
#define MANTIS_ERROR(logger, ...) MANTIS_LOG(logger, ::mantis::LogSeverity::error, __VA_ARGS__)
#define MANTIS_FATAL(logger, ...) MANTIS_LOG(logger, ::mantis::LogSeverity::fatal, __VA_ARGS__)
#define MANTIS_DEBUG_ONCE(logger, ...) MANTIS_LOG_ONCE(logger, ::mantis::LogSeverity::debug, __VA_ARGS__)
#define MANTIS_INFO_ONCE(logger, ...) MANTIS_LOG_ONCE(logger, ::mantis::LogSeverity::info, __VA_ARGS__)
#define MANTIS_WARN_ONCE(logger, ...) MANTIS_LOG_ONCE(logger, ::mantis::LogSeverity::warn, __VA_ARGS__)
#define MANTIS_ERROR_ONCE(logger, ...) MANTIS_LOG_ONCE(logger, ::mantis::LogSeverity::error, __VA_ARGS__)
#define MANTIS_FATAL_ONCE(logger, ...) MANTIS_LOG_ONCE(logger, ::mantis::LogSeverity::fatal, __VA_ARGS__)
#define MANTIS_DEBUG_THROTTLE(logger, ms, ...) MANTIS_LOG_THROTTLE(logger, ::mantis::LogSeverity::debug, ms, __VA_ARGS__)
#define MANTIS_INFO_THROTTLE(logger, ms, ...) MANTIS_LOG_THROTTLE(logger, ::mantis::LogSeverity::info, ms, __VA_ARGS__)
#define MANTIS_WARN_THROTTLE(logger, ms, ...) MANTIS_LOG_THROTTLE(logger, ::mantis::LogSeverity::warn, ms, __VA_ARGS__)
#define MANTIS_ERROR_THROTTLE(logger, ms, ...) MANTIS_LOG_THROTTLE(logger, ::mantis::LogSeverity::error, ms, __VA_ARGS__)
#define MANTIS_FATAL_THROTTLE(logger, ms, ...) MANTIS_LOG_THROTTLE(logger, ::mantis::LogSeverity::fatal, ms, __VA_ARGS__)
