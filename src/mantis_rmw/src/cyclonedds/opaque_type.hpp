// A Cyclone DDS "sertype"/"serdata" pair for opaque, already-serialised
// samples of a keyless type: Cyclone carries our CDR bytes unchanged.
//
// Cyclone DDS 0.10 calls the serdata operations from its own threads and
// through C function pointers, so none of them may throw; allocation failure
// or nonsense input from the network makes a constructor return nullptr,
// which Cyclone treats as a sample that cannot be deserialised and drops.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include "sample_buffer.hpp"

namespace mantis::rmw::cyclone {

/// The "application sample" Cyclone's dds_write()/dds_take() see for our type.
/// Writing reads data/size; taking fills *out and reception_ns.
struct OpaqueSample {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::vector<std::uint8_t>* out = nullptr;
  std::int64_t reception_ns = 0;
};

/// One sample's bytes: the CDR payload including the 4-byte encapsulation
/// header, stored with zeroed padding up to a multiple of 4 (Cyclone may read
/// up to that boundary when it builds packets). Large samples' buffers are
/// huge-page mappings reused across samples (see sample_buffer.hpp).
struct OpaqueSerdata : ddsi_serdata {
  SampleBuffer bytes;
  std::uint32_t size = 0;
  /// System time (ns) at which the serdata was built: on arrival for remote
  /// samples, at write for local ones.
  std::int64_t created_ns = 0;
};

/// A data serdata of `type` with room for `size` payload bytes (and zeroed
/// padding after them), for the caller to fill; one reference, or nullptr when
/// the allocation fails or the size is absurd.
OpaqueSerdata* make_data_serdata(const ddsi_sertype* type, std::size_t size);

/// Pads a filled data serdata to a multiple of 4 bytes as write() does: the
/// zeroed padding joins the sample and the header's option bits count it.
void pad_to_multiple_of_4(OpaqueSerdata* d);

/// Creates a new sertype for DDS type name `type_name`, to be consumed by
/// dds_create_topic_sertype (which may swap it for an identical one).
ddsi_sertype* create_opaque_sertype(const std::string& type_name);

}  // namespace mantis::rmw::cyclone
