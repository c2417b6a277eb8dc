#pragma once
/// @file
/// Error reporting for the bag library.
///
/// Two ways to fail, one per layer (STYLE.md): per-message hot paths (McapWriter::write,
/// MessageCursor::next) return a [[nodiscard]] Status; opening, closing and whole-file operations
/// throw BagError. Every message names the file and, for format problems, the byte offset.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

namespace mantis_bag
{

/// Thrown for I/O failures and malformed, truncated or hostile bag files.
class BagError : public std::runtime_error
{
public:
  explicit BagError(const std::string & what)
  : std::runtime_error(what) {}
};

/// Result of a hot-path operation: ok, or a code plus a message naming file and offset.
class [[nodiscard]] Status
{
public:
  enum class Code : std::uint8_t { kOk, kIoError, kCorrupt, kInvalidArgument, kEndOfData };

  Status() = default;
  Status(Code code, std::string message)
  : code_(code), message_(std::move(message)) {}

  static Status ok() {return {};}

  bool is_ok() const {return code_ == Code::kOk;}
  explicit operator bool() const {return is_ok();}
  Code code() const {return code_;}
  const std::string & message() const {return message_;}

private:
  Code code_ = Code::kOk;
  std::string message_;
};

}  // namespace mantis_bag
