// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INTERFACES__CDR_HPP_
#define MANTIS_INTERFACES__CDR_HPP_

/// @file
/// XCDR1 (plain CDR) primitives used by the generated codec: little-endian output with the
/// 4-byte encapsulation header, alignment counted from after the header (maximum 8).
/// The reader accepts both byte orders and validates every length against the buffer.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace mantis_interfaces
{

static_assert(std::endian::native == std::endian::little, "Mantis' CDR codec assumes a little-endian host");

/// Encapsulation identifiers (first two bytes of a serialised sample, big-endian on the wire).
inline constexpr uint8_t kCdrBigEndian = 0x00;
inline constexpr uint8_t kCdrLittleEndian = 0x01;
inline constexpr std::size_t kEncapsulationHeaderSize = 4;

/// Writes into a buffer whose size was computed beforehand by TypeSupport<T>::size().
class CdrWriter
{
public:
  /// @param origin first byte after the encapsulation header; @param capacity bytes available.
  CdrWriter(uint8_t * origin, std::size_t capacity, std::size_t offset = 0)
  : origin_(origin), capacity_(capacity), pos_(offset) {}

  template<class T>
  void put(T value)
  {
    static_assert(std::is_arithmetic_v<T>);
    if constexpr (std::is_same_v<T, bool>) {
      put<uint8_t>(value ? 1 : 0);
    } else {
      align(sizeof(T));
      if (!reserve(sizeof(T))) {return;}
      std::memcpy(origin_ + pos_, &value, sizeof(T));
      pos_ += sizeof(T);
    }
  }

  /// Writes n primitives (no length prefix; sequences put their length first).
  template<class T>
  void put_array(const T * data, std::size_t n)
  {
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
    if (n == 0) {return;}
    align(sizeof(T));
    if (!reserve(n * sizeof(T))) {return;}
    std::memcpy(origin_ + pos_, data, n * sizeof(T));
    pos_ += n * sizeof(T);
  }

  void put_string(const std::string & s)
  {
    put<uint32_t>(static_cast<uint32_t>(s.size() + 1));
    if (!reserve(s.size() + 1)) {return;}
    std::memcpy(origin_ + pos_, s.data(), s.size());
    origin_[pos_ + s.size()] = 0;
    pos_ += s.size() + 1;
  }

  /// Records the first failure (bound exceeded); later writes are ignored.
  void fail(std::string_view what)
  {
    if (error_.empty()) {error_ = std::string(what);}
    capacity_ = 0;
  }

  bool ok() const { return error_.empty(); }
  const std::string & error() const { return error_; }
  std::size_t position() const { return pos_; }

private:
  void align(std::size_t a)
  {
    std::size_t aligned = (pos_ + a - 1) & ~(a - 1);
    if (aligned != pos_ && reserve(aligned - pos_)) {
      std::memset(origin_ + pos_, 0, aligned - pos_);
      pos_ = aligned;
    }
  }
  bool reserve(std::size_t n)
  {
    if (pos_ + n <= capacity_) {return true;}
    fail("internal error: serialised size smaller than the data written");
    return false;
  }

  uint8_t * origin_;
  std::size_t capacity_;
  std::size_t pos_;
  std::string error_;
};

/// Reads from an untrusted buffer. Every get returns false on failure and records why;
/// nothing reads past the end, and no length from the buffer allocates more than the
/// buffer could hold.
class CdrReader
{
public:
  /// @param origin first byte after the encapsulation header.
  CdrReader(const uint8_t * origin, std::size_t size, bool swap)
  : origin_(origin), size_(size), swap_(swap) {}

  template<class T>
  bool get(T & value)
  {
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
    if (!align(sizeof(T)) || !need(sizeof(T))) {return false;}
    std::memcpy(&value, origin_ + pos_, sizeof(T));
    if (swap_) {value = byteswap(value);}
    pos_ += sizeof(T);
    return true;
  }

  bool get_bool(bool & value)
  {
    uint8_t b = 0;
    if (!get(b)) {return false;}
    value = b != 0;
    return true;
  }

  template<class T>
  bool get_array(T * data, std::size_t n)
  {
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
    if (n == 0) {return true;}
    if (!align(sizeof(T)) || !need(n * sizeof(T))) {return false;}
    std::memcpy(data, origin_ + pos_, n * sizeof(T));
    if (swap_ && sizeof(T) > 1) {
      for (std::size_t i = 0; i < n; ++i) {data[i] = byteswap(data[i]);}
    }
    pos_ += n * sizeof(T);
    return true;
  }

  /// Reads a sequence length and checks it against the bound and the bytes left
  /// (each element needs at least min_element_size bytes).
  bool get_length(uint32_t & n, std::size_t min_element_size, uint32_t bound);

  bool get_string(std::string & s, uint32_t bound);

  /// Adds a field name to the error path while unwinding after a failure; returns false.
  bool fail_in(std::string_view field);
  bool fail(std::string what);

  std::size_t position() const { return pos_; }
  std::size_t size() const { return size_; }
  /// "field.path: reason at offset N"
  std::string error() const;

private:
  template<class T>
  static T byteswap(T v)
  {
    if constexpr (sizeof(T) == 1) {
      return v;
    } else {
      using U = std::conditional_t<sizeof(T) == 2, uint16_t,
          std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
      U u;
      std::memcpy(&u, &v, sizeof(T));
      if constexpr (sizeof(T) == 2) {u = __builtin_bswap16(u);}
      if constexpr (sizeof(T) == 4) {u = __builtin_bswap32(u);}
      if constexpr (sizeof(T) == 8) {u = __builtin_bswap64(u);}
      std::memcpy(&v, &u, sizeof(T));
      return v;
    }
  }
  bool align(std::size_t a)
  {
    std::size_t aligned = (pos_ + a - 1) & ~(a - 1);
    if (aligned > size_) {return need(aligned - pos_);}
    pos_ = aligned;
    return true;
  }
  bool need(std::size_t n)
  {
    if (n <= size_ - pos_) {return true;}
    return fail_need(n);
  }
  bool fail_need(std::size_t n);

  const uint8_t * origin_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool swap_;
  std::string reason_;
  std::size_t fail_offset_ = 0;
  std::vector<std::string> path_;   // innermost first
};

}  // namespace mantis_interfaces

#endif  // MANTIS_INTERFACES__CDR_HPP_
