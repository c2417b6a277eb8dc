#include <gtest/gtest.h>

#include "mantis_sim/generator.hpp"
#include "mantis_sim/ground_truth.hpp"
#include "test_worlds.hpp"

TEST(GroundTruth, ListsObjectsWithRoomsAndDoorStates)
{
  mantis_sim::GeneratorParams p;
  p.seed = 4;
  mantis_sim::World w = mantis_sim::generate_world(p);
  w.doors[1].open_angle = 0.4;
  const auto mugs = mantis_sim::evaluation::objects_of_class(w, "mug");
  ASSERT_EQ(mugs.size(), 25u);
  for (const auto& m : mugs) {
    EXPECT_EQ(m.room.rfind("office", 0), 0u) << m.id << " in '" << m.room << "'";
    EXPECT_FALSE(m.support.empty());
  }
  const auto gt = mantis_sim::evaluation::ground_truth(w, {1.0, 1.0, 0.5});
  EXPECT_EQ(gt.objects.size(), w.objects.size());
  ASSERT_EQ(gt.doors.size(), 4u);
  EXPECT_DOUBLE_EQ(gt.doors[1].open_angle, 0.4);
  EXPECT_EQ(gt.doors[1].latched, w.doors[1].latched);
  EXPECT_DOUBLE_EQ(gt.robot.yaw, 0.5);
  EXPECT_TRUE(gt.boxes.empty());
}

TEST(GroundTruth, CarriesTheBoxesOfARender)
{
  mantis_sim::World w = mantis_sim::test::box_room(3.0, 4.0);
  w.objects.push_back(mantis_sim::test::make_object("m", "mug", {2.0, 2.0, 0.8}));
  const mantis_sim::Renderer r(w);
  mantis_sim::CameraMount m;
  m.x = 0.0;
  m.z = 1.0;
  m.tilt = 0.0;
  const auto res = r.render(mantis_sim::CameraIntrinsics{}, mantis_sim::base_pose_to_isometry(1, 2, 0) * m.T_base_camera());
  const auto gt = mantis_sim::evaluation::ground_truth(w, {1, 2, 0}, &res);
  ASSERT_EQ(gt.boxes.size(), 1u);
  EXPECT_EQ(gt.boxes[0].object_id, "m");
  EXPECT_EQ(gt.objects[0].room, "room");
}
