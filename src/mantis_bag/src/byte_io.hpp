#pragma once
// Little-endian encoding helpers and a bounds-checked parser over a byte span (internal).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "mantis_bag/status.hpp"

namespace mantis_bag::detail
{

/// Appends little-endian values to a growable byte vector (used for small records).
class RecordBuilder
{
public:
  explicit RecordBuilder(std::vector<std::byte> * out)
  : out_(out) {}

  void u8(std::uint8_t v) {out_->push_back(std::byte{v});}
  void u16(std::uint16_t v) {put(&v, 2);}
  void u32(std::uint32_t v) {put(&v, 4);}
  void u64(std::uint64_t v) {put(&v, 8);}
  void str(const std::string & s)
  {
    u32(static_cast<std::uint32_t>(s.size()));
    put(s.data(), s.size());
  }
  void bytes(const void * p, std::size_t n) {put(p, n);}
  void string_map(const std::map<std::string, std::string> & m)
  {
    std::uint64_t len = 0;
    for (const auto & [k, v] : m) {len += 8 + k.size() + v.size();}
    u32(static_cast<std::uint32_t>(len));
    for (const auto & [k, v] : m) {
      str(k);
      str(v);
    }
  }
  /// Starts a record: opcode + placeholder length. Returns the position to pass to end_record.
  std::size_t begin_record(std::uint8_t op)
  {
    u8(op);
    std::size_t pos = out_->size();
    u64(0);
    return pos;
  }
  void end_record(std::size_t pos)
  {
    std::uint64_t len = out_->size() - pos - 8;
    std::memcpy(out_->data() + pos, &len, 8);
  }

private:
  void put(const void * p, std::size_t n)
  {
    static_assert(std::endian::native == std::endian::little, "little-endian host assumed");
    const auto * b = static_cast<const std::byte *>(p);
    out_->insert(out_->end(), b, b + n);
  }
  std::vector<std::byte> * out_;
};

/// Bounds-checked little-endian parser. Every failure throws BagError naming the file and the
/// absolute offset of the field that did not fit.
class Parser
{
public:
  Parser(std::span<const std::byte> data, const std::string * file, std::uint64_t base_offset)
  : data_(data), file_(file), base_(base_offset) {}

  std::size_t remaining() const {return data_.size() - pos_;}
  std::size_t position() const {return pos_;}
  std::uint64_t absolute() const {return base_ + pos_;}
  bool empty() const {return pos_ == data_.size();}

  std::uint8_t u8() {return static_cast<std::uint8_t>(take(1)[0]);}
  std::uint16_t u16() {return load<std::uint16_t>();}
  std::uint32_t u32() {return load<std::uint32_t>();}
  std::uint64_t u64() {return load<std::uint64_t>();}
  std::string str(const char * what)
  {
    std::uint64_t at = absolute();
    std::uint32_t n = u32();
    if (n > remaining()) {fail_at(at, std::string(what) + " string length " + std::to_string(n) +
        " exceeds the " + std::to_string(remaining()) + " bytes left");}
    auto s = take(n);
    return {reinterpret_cast<const char *>(s.data()), s.size()};
  }
  std::span<const std::byte> take(std::size_t n)
  {
    if (n > remaining()) {
      fail_at(absolute(), "need " + std::to_string(n) + " bytes, only " +
        std::to_string(remaining()) + " left");
    }
    auto s = data_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  /// A uint32 byte-length prefixed block (Map / Array) as a sub-parser.
  Parser block(const char * what)
  {
    std::uint64_t at = absolute();
    std::uint32_t n = u32();
    if (n > remaining()) {fail_at(at, std::string(what) + " length " + std::to_string(n) +
        " exceeds the " + std::to_string(remaining()) + " bytes left");}
    Parser sub(data_.subspan(pos_, n), file_, base_ + pos_);
    pos_ += n;
    return sub;
  }
  std::map<std::string, std::string> string_map(const char * what)
  {
    Parser b = block(what);
    std::map<std::string, std::string> m;
    while (!b.empty()) {
      std::string k = b.str(what);
      m[std::move(k)] = b.str(what);
    }
    return m;
  }
  [[noreturn]] void fail_at(std::uint64_t offset, const std::string & what) const
  {
    throw BagError(*file_ + ": " + what + " at offset " + std::to_string(offset));
  }
  [[noreturn]] void fail(const std::string & what) const {fail_at(absolute(), what);}

private:
  template<typename T>
  T load()
  {
    auto s = take(sizeof(T));
    T v;
    std::memcpy(&v, s.data(), sizeof(T));
    return v;
  }
  std::span<const std::byte> data_;
  std::size_t pos_ = 0;
  const std::string * file_;
  std::uint64_t base_;
};

}  // namespace mantis_bag::detail
