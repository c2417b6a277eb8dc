// A Fast DDS TopicDataType for opaque, keyless CDR samples: our bytes
// (encapsulation header included) are the serialized payload, byte for byte.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace mantis::rmw::fastdds {

/// What DataWriter::write / DataReader::take_next_sample get as "data".
/// Writing reads `data`/`size`; taking fills `*out` and `reception_ns`.
struct OpaqueSample {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::vector<std::uint8_t>* out = nullptr;
};

/// Serialized size of a sample of `size` bytes as it goes on the wire
/// (zero-padded to a multiple of 4).
inline std::uint32_t padded_size(std::size_t size) { return static_cast<std::uint32_t>((size + 3) / 4 * 4); }

class OpaqueType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit OpaqueType(const std::string& type_name);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;
  bool is_bounded() const override { return false; }
  bool is_plain() const override { return false; }
};

}  // namespace mantis::rmw::fastdds
