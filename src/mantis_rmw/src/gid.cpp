#include "mantis_rmw/gid.hpp"

#include <cstring>

namespace mantis::rmw {

bool Gid::is_zero() const {
  for (auto b : data) {
    if (b != 0) {
      return false;
    }
  }
  return true;
}

Gid Gid::participant() const {
  Gid p = *this;
  // DDSI entity id of a participant: ENTITYID_PARTICIPANT = 0x000001c1.
  p.data[12] = 0x00;
  p.data[13] = 0x00;
  p.data[14] = 0x01;
  p.data[15] = 0xc1;
  return p;
}

bool Gid::same_participant(const Gid& other) const {
  return std::memcmp(data.data(), other.data.data(), kPrefixSize) == 0;
}

std::string Gid::to_string() const {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  s.reserve(kSize * 2 + 3);
  for (std::size_t i = 0; i < kSize; ++i) {
    if (i != 0 && i % 4 == 0) {
      s += '.';
    }
    s += kHex[data[i] >> 4];
    s += kHex[data[i] & 0xf];
  }
  return s;
}

std::ostream& operator<<(std::ostream& os, const Gid& gid) { return os << gid.to_string(); }

}  // namespace mantis::rmw

std::size_t std::hash<mantis::rmw::Gid>::operator()(const mantis::rmw::Gid& gid) const noexcept {
  // FNV-1a over the 16 bytes: GUIDs share long prefixes, so every byte counts.
  std::uint64_t h = 1469598103934665603ull;
  for (auto b : gid.data) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return static_cast<std::size_t>(h);
}
