// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_interfaces/cdr.hpp"

#include <string>

#include "mantis_interfaces/serialization.hpp"
#include "mantis_interfaces/type_info.hpp"

namespace mantis_interfaces
{

bool CdrReader::get_length(uint32_t & n, std::size_t min_element_size, uint32_t bound)
{
  if (!get(n)) {return false;}
  if (bound != 0 && n > bound) {
    return fail("sequence length " + std::to_string(n) + " exceeds its bound " +
             std::to_string(bound));
  }
  // Alignment of the first element is at most 7 bytes; the check stays conservative.
  const std::size_t left = size_ - pos_;
  if (min_element_size > 0 && n > 0 && (n - 1) > (left / min_element_size)) {
    return fail("sequence length " + std::to_string(n) + " cannot fit in the " +
             std::to_string(left) + " bytes left");
  }
  return true;
}

bool CdrReader::get_string(std::string & s, uint32_t bound)
{
  uint32_t len = 0;
  if (!get(len)) {return false;}
  if (len == 0) {   // tolerated: some writers send an empty string without the terminator
    s.clear();
    return true;
  }
  if (len > size_ - pos_) {
    return fail("string length " + std::to_string(len) + " exceeds the " +
             std::to_string(size_ - pos_) + " bytes left");
  }
  if (origin_[pos_ + len - 1] != 0) {
    return fail("string is not null-terminated");
  }
  if (bound != 0 && len - 1 > bound) {
    return fail("string length " + std::to_string(len - 1) + " exceeds its bound " +
             std::to_string(bound));
  }
  s.assign(reinterpret_cast<const char *>(origin_ + pos_), len - 1);
  pos_ += len;
  return true;
}

bool CdrReader::fail_need(std::size_t n)
{
  return fail("needs " + std::to_string(n) + " bytes, only " + std::to_string(size_ - pos_) +
           " left");
}

bool CdrReader::fail(std::string what)
{
  if (reason_.empty()) {
    reason_ = std::move(what);
    fail_offset_ = pos_;
  }
  return false;
}

bool CdrReader::fail_in(std::string_view field)
{
  path_.emplace_back(field);
  return false;
}

std::string CdrReader::error() const
{
  std::string path;
  for (auto it = path_.rbegin(); it != path_.rend(); ++it) {
    if (!path.empty()) {path += '.';}
    path += *it;
  }
  std::string out;
  if (!path.empty()) {out = "field '" + path + "': ";}
  out += reason_.empty() ? std::string("malformed data") : reason_;
  // Offsets are reported from the start of the sample (encapsulation header included).
  out += " (at byte " + std::to_string(fail_offset_ + kEncapsulationHeaderSize) + ")";
  return out;
}

Status check_encapsulation(const uint8_t * data, std::size_t size, bool & swap)
{
  if (data == nullptr || size < kEncapsulationHeaderSize) {
    return Status::error("sample of " + std::to_string(size) +
             " bytes is shorter than the 4-byte CDR encapsulation header");
  }
  if (data[0] != 0x00 || (data[1] != kCdrLittleEndian && data[1] != kCdrBigEndian)) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "unsupported CDR encapsulation 0x%02x%02x", data[0],
      data[1]);
    return Status::error(std::string(buf) + " (expected plain CDR, 0x0000 or 0x0001)");
  }
  swap = data[1] == kCdrBigEndian;
  return {};
}

Status reader_error(const TypeInfo & info, const CdrReader & r)
{
  return Status::error(std::string(info.ros_name) + ": " + r.error());
}

std::size_t primitive_size(TypeId id)
{
  switch (id) {
    case TypeId::kBool: case TypeId::kByte: case TypeId::kChar: case TypeId::kInt8:
    case TypeId::kUInt8:
      return 1;
    case TypeId::kInt16: case TypeId::kUInt16:
      return 2;
    case TypeId::kFloat32: case TypeId::kInt32: case TypeId::kUInt32:
      return 4;
    case TypeId::kFloat64: case TypeId::kInt64: case TypeId::kUInt64:
      return 8;
    case TypeId::kString: case TypeId::kNested:
      return 0;
  }
  return 0;
}

std::string_view type_id_name(TypeId id)
{
  switch (id) {
    case TypeId::kBool: return "bool";
    case TypeId::kByte: return "byte";
    case TypeId::kChar: return "char";
    case TypeId::kFloat32: return "float32";
    case TypeId::kFloat64: return "float64";
    case TypeId::kInt8: return "int8";
    case TypeId::kUInt8: return "uint8";
    case TypeId::kInt16: return "int16";
    case TypeId::kUInt16: return "uint16";
    case TypeId::kInt32: return "int32";
    case TypeId::kUInt32: return "uint32";
    case TypeId::kInt64: return "int64";
    case TypeId::kUInt64: return "uint64";
    case TypeId::kString: return "string";
    case TypeId::kNested: return "nested";
  }
  return "unknown";
}

}  // namespace mantis_interfaces
