#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "mantis_sim/generator.hpp"
#include "mantis_sim/objects.hpp"
#include "mantis_sim/world_yaml.hpp"

namespace
{

std::map<std::string, int> class_counts(const mantis_sim::World& w)
{
  std::map<std::string, int> n;
  for (const auto& o : w.objects) {
    ++n[o.object_class];
  }
  return n;
}

}  // namespace

TEST(Generator, SameSeedGivesSameBytes)
{
  mantis_sim::GeneratorParams p;
  p.seed = 7;
  EXPECT_EQ(mantis_sim::world_to_yaml(mantis_sim::generate_world(p)),
            mantis_sim::world_to_yaml(mantis_sim::generate_world(p)));
  mantis_sim::GeneratorParams q = p;
  q.seed = 8;
  EXPECT_NE(mantis_sim::world_to_yaml(mantis_sim::generate_world(p)),
            mantis_sim::world_to_yaml(mantis_sim::generate_world(q)));
}

TEST(Generator, FourOfficesHaveTheInventoryOfThePaper)
{
  mantis_sim::GeneratorParams p;
  p.seed = 4;
  const mantis_sim::World w = mantis_sim::generate_world(p);
  const auto n = class_counts(w);
  EXPECT_EQ(n.at("mug"), 25);
  EXPECT_EQ(n.at("paper_cup"), 10);
  EXPECT_EQ(n.at("stapler"), 6);
  EXPECT_GE(n.at("poster"), 8);
  EXPECT_EQ(w.doors.size(), 4u);
  EXPECT_EQ(w.annotations.doors.size(), 4u);
  EXPECT_EQ(w.annotations.desks.size(), 8u);
  for (const auto& d : w.doors) {
    EXPECT_EQ(d.open_angle, 0.0) << d.id;  // closed
  }
}

TEST(Generator, DeskObjectsRestOnTheirDeskTops)
{
  mantis_sim::GeneratorParams p;
  p.seed = 5;
  p.offices = 3;
  const mantis_sim::World w = mantis_sim::generate_world(p);
  int on_desks = 0;
  for (const auto& o : w.objects) {
    const mantis_sim::Furniture* f = w.find_furniture(o.support);
    if (!f) {
      continue;
    }
    ++on_desks;
    EXPECT_DOUBLE_EQ(o.pose.position.z(), f->size.z()) << o.id;
    // Object origin inside the desk top rectangle.
    const double c = std::cos(-f->pose.yaw), s = std::sin(-f->pose.yaw);
    const double dx = o.pose.position.x() - f->pose.x, dy = o.pose.position.y() - f->pose.y;
    EXPECT_LE(std::abs(c * dx - s * dy), f->size.x() / 2 + 1e-9) << o.id;
    EXPECT_LE(std::abs(s * dx + c * dy), f->size.y() / 2 + 1e-9) << o.id;
  }
  EXPECT_GT(on_desks, 40);
}

TEST(Generator, CommittedOffice4MatchesTheGenerator)
{
  const std::string path = std::string(MANTIS_SIM_WORLDS_DIR) + "/office4.yaml";
  std::ifstream in(path);
  if (!in) {
    GTEST_SKIP() << "no committed world at " << path;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  mantis_sim::GeneratorParams p;
  p.seed = 4;
  p.offices = 4;
  EXPECT_EQ(ss.str(), mantis_sim::world_to_yaml(mantis_sim::generate_world(p)))
    << "regenerate with: mantis-sim generate --seed 4 --offices 4 --out config/worlds/office4.yaml";
}

TEST(Generator, InvalidParamsAreRejected)
{
  mantis_sim::GeneratorParams p;
  p.offices = 0;
  EXPECT_THROW(mantis_sim::generate_world(p), std::invalid_argument);
  p.offices = 1;
  p.mugs = 500;
  EXPECT_THROW(mantis_sim::generate_world(p), std::invalid_argument);
}
