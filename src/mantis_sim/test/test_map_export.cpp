#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "mantis_sim/generator.hpp"
#include "mantis_sim/map_export.hpp"
#include "test_worlds.hpp"

using mantis_sim::OccupancyGrid;

TEST(MapExport, CellsAreOccupiedFreeOrUnknown)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  mantis_sim::Furniture f;
  f.id = "desk";
  f.type = "desk";
  f.pose = {2.5, 1.0, 0.0};
  f.size = {0.7, 1.4, 0.75};
  f.material = "wood";
  w.furniture.push_back(f);
  const OccupancyGrid g = mantis_sim::make_occupancy_grid(w);
  EXPECT_DOUBLE_EQ(g.resolution, 0.05);
  EXPECT_EQ(g.at({2.0, 2.0}), OccupancyGrid::kFree);
  EXPECT_EQ(g.at({4.0, 1.0}), OccupancyGrid::kOccupied);   // east wall
  EXPECT_EQ(g.at({2.5, 1.0}), OccupancyGrid::kOccupied);   // desk
  EXPECT_EQ(g.at({0.0, 2.0}), OccupancyGrid::kOccupied);   // closed door leaf
  EXPECT_EQ(g.at({4.3, 2.0}), OccupancyGrid::kUnknown);    // outside the building
  w.doors[0].open_angle = M_PI / 2;
  const OccupancyGrid open = mantis_sim::make_occupancy_grid(w);
  EXPECT_EQ(open.at({0.0, 2.0}), OccupancyGrid::kFree);    // doorway once the door is open
  for (uint8_t c : g.cells) {
    ASSERT_TRUE(c == 0 || c == 205 || c == 254);
  }
}

TEST(MapExport, WritesMapServerFiles)
{
  mantis_sim::GeneratorParams p;
  p.offices = 2;
  const mantis_sim::World w = mantis_sim::generate_world(p);
  const std::filesystem::path dir = std::filesystem::path(MANTIS_TEST_BINARY_DIR) / "map_export_test";
  std::filesystem::create_directories(dir);
  const OccupancyGrid g = mantis_sim::make_occupancy_grid(w);
  mantis_sim::write_map(g, dir.string(), "map");
  mantis_sim::write_annotations(w, (dir / "annotations.yaml").string());
  const YAML::Node y = YAML::LoadFile((dir / "map.yaml").string());
  EXPECT_EQ(y["image"].as<std::string>(), "map.pgm");
  EXPECT_DOUBLE_EQ(y["resolution"].as<double>(), 0.05);
  EXPECT_EQ(y["origin"].size(), 3u);
  EXPECT_DOUBLE_EQ(y["origin"][0].as<double>(), g.origin.x());
  EXPECT_EQ(y["negate"].as<int>(), 0);
  EXPECT_DOUBLE_EQ(y["occupied_thresh"].as<double>(), 0.65);
  EXPECT_DOUBLE_EQ(y["free_thresh"].as<double>(), 0.196);
  std::ifstream pgm(dir / "map.pgm", std::ios::binary);
  std::string magic, comment;
  int width = 0, height = 0, maxval = 0;
  pgm >> magic;
  pgm.ignore(1);
  std::getline(pgm, comment);
  pgm >> width >> height >> maxval;
  pgm.ignore(1);
  EXPECT_EQ(magic, "P5");
  EXPECT_EQ(width, g.width);
  EXPECT_EQ(height, g.height);
  EXPECT_EQ(maxval, 255);
  std::vector<uint8_t> cells(static_cast<size_t>(width) * height);
  pgm.read(reinterpret_cast<char*>(cells.data()), static_cast<std::streamsize>(cells.size()));
  EXPECT_EQ(cells, g.cells);
  const YAML::Node a = YAML::LoadFile((dir / "annotations.yaml").string());
  EXPECT_EQ(a["doors"].size(), 2u);
  EXPECT_EQ(a["desks"].size(), 4u);
  EXPECT_TRUE(a["doors"][0]["approach"]["yaw"].IsDefined());
  EXPECT_GE(a["desks"][0]["scan_poses"].size(), 1u);
  // Approach and scan poses are in free space.
  for (const auto& d : w.annotations.doors) {
    EXPECT_EQ(g.at({d.approach.x, d.approach.y}), OccupancyGrid::kFree) << d.door;
  }
  for (const auto& d : w.annotations.desks) {
    for (const auto& sp : d.scan_poses) {
      EXPECT_EQ(g.at({sp.x, sp.y}), OccupancyGrid::kFree) << d.desk;
    }
  }
}
