// Global identifier of a DDS entity (participant, reader or writer).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

namespace mantis::rmw {

/// The 16-byte DDS GUID: a 12-byte participant prefix followed by a 4-byte
/// entity id. The participant's own GUID has entity id 00 00 01 c1. This is
/// the `Gid` of rmw_dds_common (char[16]) from ROS 2 Iron on.
struct Gid {
  static constexpr std::size_t kSize = 16;
  static constexpr std::size_t kPrefixSize = 12;
  std::array<std::uint8_t, kSize> data{};

  /// True when every byte is zero (a default-constructed Gid).
  bool is_zero() const;
  /// The Gid of the participant this entity belongs to: the same prefix with
  /// entity id 00 00 01 c1.
  Gid participant() const;
  /// True when both entities have the same 12-byte participant prefix.
  bool same_participant(const Gid& other) const;
  /// 32 lowercase hex digits, with '.' after each 4-byte group:
  /// "01102b3c.4d5e6f70.81929394.000001c1".
  std::string to_string() const;

  auto operator<=>(const Gid&) const = default;
};

std::ostream& operator<<(std::ostream& os, const Gid& gid);

}  // namespace mantis::rmw

template <>
struct std::hash<mantis::rmw::Gid> {
  std::size_t operator()(const mantis::rmw::Gid& gid) const noexcept;
};
