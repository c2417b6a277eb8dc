#include <gtest/gtest.h>

#include <cmath>

#include "mantis_sim/base.hpp"
#include "test_worlds.hpp"

using mantis_sim::BaseParams;
using mantis_sim::DiffDriveBase;

TEST(Base, StopsAtAWallAndReportsContact)
{
  mantis_sim::World w = mantis_sim::test::box_room(4.0, 4.0);
  DiffDriveBase base(w, BaseParams{}, {2.0, 2.0, 0.0});
  bool contact = false;
  for (int i = 0; i < 100 && !contact; ++i) {
    const auto r = base.step({0.5, 0.0}, 0.1);
    if (r.contact) {
      contact = true;
      EXPECT_EQ(r.contact_id, "east");
      EXPECT_EQ(r.contact_kind, "wall");
    }
  }
  ASSERT_TRUE(contact);
  // Stopped within one sub-step of touching the inner face (x = 3.94) with its 0.3 m radius.
  EXPECT_LT(base.pose().x, 3.94 - 0.3);
  EXPECT_GT(base.pose().x, 3.94 - 0.3 - 0.011);
  const double x = base.pose().x;
  EXPECT_TRUE(base.step({0.5, 0.0}, 0.1).contact);
  EXPECT_EQ(base.pose().x, x);
  // It can still back away.
  EXPECT_FALSE(base.step({-0.5, 0.0}, 0.1).contact);
  EXPECT_LT(base.pose().x, x);
}

TEST(Base, LatchedDoorDoesNotOpenWhenPushed)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  DiffDriveBase base(w, BaseParams{}, {-1.5, 2.0, 0.0});
  mantis_sim::BaseStepResult last;
  for (int i = 0; i < 60; ++i) {
    last = base.step({0.4, 0.0}, 0.1);
    if (last.contact) {
      break;
    }
  }
  EXPECT_TRUE(last.contact);
  EXPECT_EQ(last.contact_id, "door");
  EXPECT_EQ(w.doors[0].open_angle, 0.0);
  EXPECT_LT(base.pose().x, -0.02 - 0.29);
}

TEST(Base, UnlatchedDoorSwingsOpenWhenPushed)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(false);
  DiffDriveBase base(w, BaseParams{}, {-1.5, 2.0, 0.0});
  int pushed = 0;
  for (int i = 0; i < 60; ++i) {
    const auto r = base.step({0.4, 0.0}, 0.1);
    ASSERT_FALSE(r.contact) << "blocked by " << r.contact_id << " at x = " << base.pose().x;
    pushed += r.pushed_door == 0 ? 1 : 0;
  }
  EXPECT_GT(pushed, 0);
  EXPECT_GT(base.pose().x, 0.5);  // went through into the room
  EXPECT_GT(w.doors[0].open_angle, 0.5);
}

TEST(Base, DoorDoesNotOpenTowardsThePusher)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(false);
  // From inside the room the door would have to be pulled.
  DiffDriveBase base(w, BaseParams{}, {1.5, 2.0, M_PI});
  mantis_sim::BaseStepResult last;
  for (int i = 0; i < 60 && !last.contact; ++i) {
    last = base.step({0.4, 0.0}, 0.1);
  }
  EXPECT_TRUE(last.contact);
  EXPECT_EQ(last.contact_id, "door");
  EXPECT_EQ(w.doors[0].open_angle, 0.0);
}

TEST(Base, OdometryTracksMotionWithSmallDrift)
{
  mantis_sim::World w = mantis_sim::test::box_room(6.0, 6.0);
  BaseParams p;
  p.seed = 2;
  DiffDriveBase base(w, p, {1.0, 1.0, 0.0});
  for (int i = 0; i < 40; ++i) {
    base.step({0.5, 0.3}, 0.1);
  }
  // True displacement in the start frame vs odometry.
  const double dx = base.pose().x - 1.0;
  const double dy = base.pose().y - 1.0;
  const double dist = std::hypot(dx, dy);
  EXPECT_GT(dist, 1.0);
  EXPECT_NEAR(base.odometry().pose.x, dx, 0.05 * dist);
  EXPECT_NEAR(base.odometry().pose.y, dy, 0.05 * dist);
  EXPECT_NEAR(base.odometry().pose.yaw, base.pose().yaw, 0.05);
  EXPECT_NE(base.odometry().pose.x, dx);  // noisy, not a copy of the truth
}

TEST(Base, StartInsideAnObstacleIsRejected)
{
  mantis_sim::World w = mantis_sim::test::box_room(4.0, 4.0);
  EXPECT_THROW(DiffDriveBase(w, BaseParams{}, {0.1, 2.0, 0.0}), std::invalid_argument);
}

TEST(Base, PressingTheHandleUnlatchesTheDoor)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  EXPECT_FALSE(mantis_sim::press_door_handle(w, 0, 0.2));  // not far enough
  EXPECT_TRUE(w.doors[0].latched);
  EXPECT_TRUE(mantis_sim::press_door_handle(w, 0, 0.5));
  EXPECT_FALSE(w.doors[0].latched);
  DiffDriveBase base(w, BaseParams{}, {-1.5, 2.0, 0.0});
  for (int i = 0; i < 60; ++i) {
    ASSERT_FALSE(base.step({0.4, 0.0}, 0.1).contact);
  }
  EXPECT_GT(w.doors[0].open_angle, 0.5);
  EXPECT_THROW(mantis_sim::press_door_handle(w, 0, 1.5), std::invalid_argument);
  EXPECT_THROW(mantis_sim::press_door_handle(w, 3, 0.5), std::out_of_range);
}

TEST(Base, LockedDoorStaysLatched)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  w.doors[0].locked = true;
  EXPECT_FALSE(mantis_sim::press_door_handle(w, 0, mantis_sim::kMaxLeverAngle));
  EXPECT_TRUE(w.doors[0].latched);
}
