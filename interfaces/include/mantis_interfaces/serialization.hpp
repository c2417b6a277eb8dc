// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INTERFACES__SERIALIZATION_HPP_
#define MANTIS_INTERFACES__SERIALIZATION_HPP_

/// @file
/// Typed CDR (XCDR1, little-endian, 4-byte encapsulation header) for generated messages.
///
///   sensor_msgs::msg::Image img; ...
///   std::vector<uint8_t> bytes;
///   if (auto st = mantis_interfaces::serialize(img, bytes); !st.ok()) { ... st.message() ... }
///   sensor_msgs::msg::Image back;
///   auto st2 = mantis_interfaces::deserialize(bytes.data(), bytes.size(), back);
///
/// `prefix` reserves bytes right after the encapsulation header that belong to the
/// alignment stream (e.g. the 16-byte request header of rmw_cyclonedds services).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mantis_interfaces/cdr.hpp"
#include "mantis_interfaces/status.hpp"
#include "mantis_interfaces/type_info.hpp"
#include "mantis_interfaces/type_support.hpp"

namespace mantis_interfaces
{

template<GeneratedMessage T>
const TypeInfo & type_info()
{
  return TypeSupport<T>::info();
}

/// Bytes of the serialised sample, encapsulation header and prefix included.
template<GeneratedMessage T>
std::size_t serialized_size(const T & msg, std::size_t prefix = 0)
{
  return kEncapsulationHeaderSize + TypeSupport<T>::size(msg, prefix);
}

/// Serialises into buffer[0, size) where size == serialized_size(msg, prefix).
template<GeneratedMessage T>
Status serialize_into(const T & msg, uint8_t * buffer, std::size_t size, std::size_t prefix = 0)
{
  if (size < kEncapsulationHeaderSize + prefix) {
    return Status::error("buffer too small for the CDR header");
  }
  buffer[0] = 0x00;
  buffer[1] = kCdrLittleEndian;
  buffer[2] = 0x00;
  buffer[3] = 0x00;
  CdrWriter w(buffer + kEncapsulationHeaderSize, size - kEncapsulationHeaderSize, prefix);
  TypeSupport<T>::write(w, msg);
  if (!w.ok()) {
    return Status::error(std::string(TypeSupport<T>::info().ros_name) + ": " + w.error());
  }
  return {};
}

template<GeneratedMessage T>
Status serialize(const T & msg, std::vector<uint8_t> & out, std::size_t prefix = 0)
{
  out.resize(serialized_size(msg, prefix));
  return serialize_into(msg, out.data(), out.size(), prefix);
}

/// Non-template part of deserialize(): checks the header, returns the byte-swap flag.
Status check_encapsulation(const uint8_t * data, std::size_t size, bool & swap);
Status reader_error(const TypeInfo & info, const CdrReader & r);

template<GeneratedMessage T>
Status deserialize(const uint8_t * data, std::size_t size, T & msg, std::size_t prefix = 0)
{
  bool swap = false;
  if (Status st = check_encapsulation(data, size, swap); !st.ok()) {
    return Status::error(std::string(TypeSupport<T>::info().ros_name) + ": " + st.message());
  }
  if (size - kEncapsulationHeaderSize < prefix) {
    return Status::error(std::string(TypeSupport<T>::info().ros_name) +
             ": sample shorter than its " + std::to_string(prefix) + "-byte prefix");
  }
  CdrReader r(data + kEncapsulationHeaderSize, size - kEncapsulationHeaderSize, swap);
  if (prefix > 0) {
    std::vector<uint8_t> skip(prefix);
    r.get_array(skip.data(), prefix);
  }
  if (!TypeSupport<T>::read(r, msg)) {
    return reader_error(TypeSupport<T>::info(), r);
  }
  return {};
}

}  // namespace mantis_interfaces

#endif  // MANTIS_INTERFACES__SERIALIZATION_HPP_
