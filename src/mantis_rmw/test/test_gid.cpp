#include <gtest/gtest.h>

#include <sstream>
#include <unordered_set>

#include "mantis_rmw/gid.hpp"

namespace mantis::rmw {
namespace {

Gid make_gid(std::uint8_t prefix_seed, std::uint32_t entity) {
  Gid g;
  for (std::size_t i = 0; i < Gid::kPrefixSize; ++i) {
    g.data[i] = static_cast<std::uint8_t>(prefix_seed + i);
  }
  g.data[12] = static_cast<std::uint8_t>(entity >> 24);
  g.data[13] = static_cast<std::uint8_t>(entity >> 16);
  g.data[14] = static_cast<std::uint8_t>(entity >> 8);
  g.data[15] = static_cast<std::uint8_t>(entity);
  return g;
}

TEST(Gid, PrintsGroupedHex) {
  const Gid g = make_gid(0x10, 0x000001c1);
  EXPECT_EQ(g.to_string(), "10111213.14151617.18191a1b.000001c1");
  std::ostringstream os;
  os << g;
  EXPECT_EQ(os.str(), g.to_string());
}

TEST(Gid, ParticipantKeepsPrefixAndSetsParticipantEntityId) {
  const Gid writer = make_gid(0x20, 0x00000103);
  const Gid p = writer.participant();
  EXPECT_TRUE(p.same_participant(writer));
  EXPECT_EQ(p, make_gid(0x20, 0x000001c1));
  EXPECT_FALSE(writer.same_participant(make_gid(0x21, 0x00000103)));
}

TEST(Gid, ZeroAndOrdering) {
  EXPECT_TRUE(Gid{}.is_zero());
  EXPECT_FALSE(make_gid(1, 0).is_zero());
  EXPECT_LT(make_gid(1, 2), make_gid(1, 3));
}

TEST(Gid, HashSeparatesEntitiesOfOneParticipant) {
  std::unordered_set<Gid> set;
  for (std::uint32_t e = 0; e < 1000; ++e) {
    set.insert(make_gid(0x30, e));
  }
  EXPECT_EQ(set.size(), 1000u);
  std::unordered_set<std::size_t> hashes;
  for (const auto& g : set) {
    hashes.insert(std::hash<Gid>{}(g));
  }
  EXPECT_EQ(hashes.size(), 1000u);
}

}  // namespace
}  // namespace mantis::rmw
