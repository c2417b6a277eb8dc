#include "opaque_type.hpp"

#include <cstring>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace mantis::rmw::fastdds {

namespace rtps = eprosima::fastrtps::rtps;

OpaqueType::OpaqueType(const std::string& type_name) {
  setName(type_name.c_str());
  // Only a hint for preallocated pools; endpoints use dynamic payload memory.
  m_typeSize = 4;
  m_isGetKeyDefined = false;
}

bool OpaqueType::serialize(void* data, rtps::SerializedPayload_t* payload) {
  const auto* s = static_cast<const OpaqueSample*>(data);
  if (s == nullptr || s->data == nullptr || s->size < 4) {
    return false;
  }
  const std::uint32_t total = padded_size(s->size);
  // Fast DDS reserved the payload with getSerializedSizeProvider's size.
  if (payload->max_size < total) {
    return false;
  }
  // The payload carries the encapsulation header as its first 4 bytes; Fast
  // DDS sends payload->data unchanged. `encapsulation` only mirrors byte 1.
  std::memcpy(payload->data, s->data, s->size);
  const std::uint32_t pad = total - static_cast<std::uint32_t>(s->size);
  if (pad != 0) {
    std::memset(payload->data + s->size, 0, pad);
    payload->data[3] = static_cast<rtps::octet>((payload->data[3] & 0xfc) | pad);
  }
  payload->length = total;
  payload->encapsulation = (s->data[1] & 1) != 0 ? CDR_LE : CDR_BE;
  return true;
}

bool OpaqueType::deserialize(rtps::SerializedPayload_t* payload, void* data) {
  auto* s = static_cast<OpaqueSample*>(data);
  if (s == nullptr || s->out == nullptr || payload->length < 4) {
    return false;
  }
  s->out->assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<std::uint32_t()> OpaqueType::getSerializedSizeProvider(void* data) {
  const auto* s = static_cast<const OpaqueSample*>(data);
  const std::uint32_t size = s != nullptr ? padded_size(s->size) : 4;
  return [size] { return size; };
}

void* OpaqueType::createData() { return new OpaqueSample(); }

void OpaqueType::deleteData(void* data) { delete static_cast<OpaqueSample*>(data); }

bool OpaqueType::getKey(void*, rtps::InstanceHandle_t*, bool) { return false; }

}  // namespace mantis::rmw::fastdds
