// Metadata that comes with a received message.
#pragma once

#include <cstdint>
#include <vector>

#include "mantis_rmw/gid.hpp"

namespace mantis {

struct MessageInfo {
  /// Time the publisher attached (ns since the Unix epoch).
  std::int64_t source_timestamp_ns = 0;
  /// When the message reached this process (ns since the Unix epoch).
  std::int64_t received_timestamp_ns = 0;
  /// GUID of the publisher's DDS writer.
  rmw::Gid publisher_gid;
  /// Delivered by the intra-process manager (no serialisation).
  bool from_intra_process = false;
};

/// A message as CDR bytes (4-byte encapsulation header included), as it
/// travels in DDS. Generic subscriptions and bag tools use it.
struct SerializedMessage {
  std::vector<std::uint8_t> data;
  MessageInfo info;
};

}  // namespace mantis
