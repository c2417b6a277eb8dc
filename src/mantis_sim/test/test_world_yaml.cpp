#include <gtest/gtest.h>

#include <string>

#include "mantis_sim/generator.hpp"
#include "mantis_sim/world_yaml.hpp"
#include "test_worlds.hpp"

using mantis_sim::parse_world;
using mantis_sim::WorldFormatError;

namespace
{

const char* kMinimal = R"(mantis_world: 1
name: tiny
materials:
  paint: {albedo: [0.5, 0.5, 0.5], laser_reflectance: 0.7}
rooms:
  - {id: r, kind: office, min: [0, 0], max: [3, 3], floor_material: paint}
walls:
  - {id: w, start: [0, 0], end: [3, 0], thickness: 0.1, height: 2.5, material: paint}
)";

std::string error_of(const std::string& text)
{
  try {
    parse_world(text, "bad.yaml");
  } catch (const WorldFormatError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to)
{
  const size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

}  // namespace

TEST(WorldYaml, ParsesMinimalWorld)
{
  const mantis_sim::World w = parse_world(kMinimal, "tiny.yaml");
  ASSERT_EQ(w.walls.size(), 1u);
  EXPECT_DOUBLE_EQ(w.walls[0].thickness, 0.1);
  EXPECT_DOUBLE_EQ(w.walls[0].end.x(), 3.0);
  EXPECT_DOUBLE_EQ(w.materials.at("paint").laser_reflectance, 0.7);
  EXPECT_DOUBLE_EQ(w.materials.at("paint").specular, 0.0);  // default
}

TEST(WorldYaml, RoundTripIsByteIdentical)
{
  mantis_sim::GeneratorParams p;
  p.seed = 11;
  p.offices = 2;
  const mantis_sim::World w = mantis_sim::generate_world(p);
  const std::string a = mantis_sim::world_to_yaml(w);
  const std::string b = mantis_sim::world_to_yaml(parse_world(a, "roundtrip"));
  EXPECT_EQ(a, b);
}

TEST(WorldYaml, WrongTypeNamesFileKeyLineAndExpectation)
{
  const std::string msg = error_of(replace(kMinimal, "thickness: 0.1", "thickness: thick"));
  EXPECT_NE(msg.find("bad.yaml:8"), std::string::npos) << msg;
  EXPECT_NE(msg.find("walls[0].thickness"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;
}

TEST(WorldYaml, OutOfRangeValueIsRejected)
{
  const std::string msg = error_of(replace(kMinimal, "laser_reflectance: 0.7", "laser_reflectance: 1.7"));
  EXPECT_NE(msg.find("materials.paint.laser_reflectance"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[0, 1]"), std::string::npos) << msg;
}

TEST(WorldYaml, UnknownKeyIsRejected)
{
  const std::string msg = error_of(replace(kMinimal, "height: 2.5", "hieght: 2.5"));
  EXPECT_NE(msg.find("walls[0].hieght"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
}

TEST(WorldYaml, MissingRequiredKeyIsRejected)
{
  const std::string msg = error_of(replace(kMinimal, ", material: paint}", "}"));
  EXPECT_NE(msg.find("walls[0].material"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
}

TEST(WorldYaml, UnknownMaterialReferenceIsRejected)
{
  const std::string msg = error_of(replace(kMinimal, ", material: paint}", ", material: marble}"));
  EXPECT_NE(msg.find("walls[0].material"), std::string::npos) << msg;
  EXPECT_NE(msg.find("marble"), std::string::npos) << msg;
}

TEST(WorldYaml, DoorwayMustFitItsWall)
{
  const std::string text = std::string(kMinimal) + "doorways:\n  - {id: d, wall: w, center: 2.8, width: 0.9}\n";
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("doorways[0].center"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not fit"), std::string::npos) << msg;
}

TEST(WorldYaml, BadEnumAndListLengthAreRejected)
{
  EXPECT_NE(error_of(replace(kMinimal, "kind: office", "kind: kitchen")).find("expected one of"), std::string::npos);
  const std::string msg = error_of(replace(kMinimal, "max: [3, 3]", "max: [3, 3, 3]"));
  EXPECT_NE(msg.find("rooms[0].max"), std::string::npos) << msg;
  EXPECT_NE(msg.find("list of 2 numbers"), std::string::npos) << msg;
}

TEST(WorldYaml, SyntaxErrorNamesTheFile)
{
  const std::string msg = error_of("mantis_world: 1\nrooms: [ {id: r\n");
  EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("syntax"), std::string::npos) << msg;
}

TEST(WorldYaml, MissingFileThrowsRuntimeError)
{
  EXPECT_THROW(mantis_sim::load_world("/nonexistent/world.yaml"), std::runtime_error);
}

TEST(WorldYaml, DuplicateIdIsRejected)
{
  mantis_sim::World w = mantis_sim::test::box_room();
  w.walls[1].id = "south";
  try {
    mantis_sim::validate_world(w, "code");
    FAIL() << "duplicate id accepted";
  } catch (const WorldFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("walls[1].id"), std::string::npos) << e.what();
  }
}
