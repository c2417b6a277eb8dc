#include <gtest/gtest.h>

#include <cmath>

#include "mantis_sim/lidar.hpp"
#include "test_worlds.hpp"

TEST(Lidar, RangesToKnownWalls)
{
  const mantis_sim::World w = mantis_sim::test::box_room(4.0, 4.0);
  const mantis_sim::Renderer r(w);
  mantis_sim::LidarParams p;
  p.range_sigma = 0.0;
  // Base at (1, 2) facing +x; sensor 0.2 m ahead => at (1.2, 2).
  const auto scan = mantis_sim::simulate_lidar(r, {1.0, 2.0, 0.0}, p);
  ASSERT_EQ(scan.ranges.size(), 361u);
  EXPECT_NEAR(scan.angle_max, M_PI / 2, 1e-12);
  EXPECT_NEAR(scan.ranges[180], 4.0 - 0.06 - 1.2, 1e-4);       // ahead: east wall
  EXPECT_NEAR(scan.ranges[0], 2.0 - 0.06, 1e-4);               // right (-90 deg): south wall
  EXPECT_NEAR(scan.ranges[360], 2.0 - 0.06, 1e-4);             // left: north wall
  EXPECT_NEAR(scan.ranges[270], (2.0 - 0.06) * std::sqrt(2.0), 1e-3);  // 45 deg left
}

TEST(Lidar, NoiseIsSeededAndBounded)
{
  const mantis_sim::World w = mantis_sim::test::box_room(4.0, 4.0);
  const mantis_sim::Renderer r(w);
  mantis_sim::LidarParams p;
  p.range_sigma = 0.01;
  p.seed = 3;
  const auto a = mantis_sim::simulate_lidar(r, {1.0, 2.0, 0.0}, p, 5);
  const auto b = mantis_sim::simulate_lidar(r, {1.0, 2.0, 0.0}, p, 5);
  const auto c = mantis_sim::simulate_lidar(r, {1.0, 2.0, 0.0}, p, 6);
  EXPECT_EQ(a.ranges, b.ranges);
  EXPECT_NE(a.ranges, c.ranges);
  double sum2 = 0.0;
  for (int i = 150; i <= 210; ++i) {
    const double a_i = -M_PI / 2 + i * M_PI / 360.0;
    const double truth = (4.0 - 0.06 - 1.2) / std::cos(a_i);
    sum2 += std::pow(a.ranges[i] - truth, 2);
  }
  const double rms = std::sqrt(sum2 / 61);
  EXPECT_GT(rms, 0.005);
  EXPECT_LT(rms, 0.02);
}

TEST(Lidar, DarkSurfacesGiveNoReturn)
{
  mantis_sim::World w = mantis_sim::test::box_room(4.0, 4.0);
  w.materials["paint"].laser_reflectance = 0.01;
  const mantis_sim::Renderer r(w);
  const auto scan = mantis_sim::simulate_lidar(r, {1.0, 2.0, 0.0}, mantis_sim::LidarParams{});
  EXPECT_TRUE(std::isinf(scan.ranges[180]));
}
