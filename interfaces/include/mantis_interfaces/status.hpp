// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INTERFACES__STATUS_HPP_
#define MANTIS_INTERFACES__STATUS_HPP_

#include <string>
#include <utility>

namespace mantis_interfaces
{

/// Result of a codec operation on a hot path: ok, or an error message a caller can show.
class [[nodiscard]] Status
{
public:
  Status() = default;
  static Status error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const std::string & message() const { return message_; }

private:
  explicit Status(std::string message) : failed_(true), message_(std::move(message)) {}
  bool failed_ = false;
  std::string message_;
};

}  // namespace mantis_interfaces

#endif  // MANTIS_INTERFACES__STATUS_HPP_
