// SimDynamics: base, doors and arm stepped together, with contacts reported.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "mantis_sim/sim_dynamics.hpp"
#include "test_worlds.hpp"

namespace
{
mantis_sim::ArmModel arm_model()
{
  return mantis_sim::ArmModel::from_urdf_file(std::string(MANTIS_SIM_ROBOT_DIR) + "/mantis.urdf");
}
}  // namespace

TEST(SimDynamics, BaseContactWithALatchedDoorIsReported)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  mantis_sim::SimDynamics dyn(w, {}, {-1.5, 2.0, 0.0}, arm_model());
  bool reported = false;
  for (int k = 0; k < 200 && !reported; ++k) {
    const auto r = dyn.step({0.4, 0.0}, 0.02);
    for (const auto& c : r.contacts) {
      if (c.body == "base" && c.obstacle_id == "door" && c.obstacle_kind == "door") {
        reported = true;
      }
    }
    EXPECT_TRUE(r.changed_doors.empty());
  }
  EXPECT_TRUE(reported);
  EXPECT_EQ(w.doors[0].open_angle, 0.0);
}

TEST(SimDynamics, BasePushesAnUnlatchedDoorAndReportsTheChange)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(false);
  mantis_sim::SimDynamics dyn(w, {}, {-1.5, 2.0, 0.0}, arm_model());
  bool changed = false;
  for (int k = 0; k < 300; ++k) {
    const auto r = dyn.step({0.4, 0.0}, 0.02);
    changed = changed || std::find(r.changed_doors.begin(), r.changed_doors.end(), 0u) != r.changed_doors.end();
    ASSERT_FALSE(r.base.contact) << r.base.contact_id;
  }
  EXPECT_TRUE(changed);
  EXPECT_GT(dyn.base().pose().x, 0.5);
  EXPECT_GT(w.doors[0].open_angle, 0.5);
}

TEST(SimDynamics, ArmIntoADeskIsReportedAsAContact)
{
  mantis_sim::World w = mantis_sim::test::room_with_desk();
  mantis_sim::SimDynamics dyn(w, {}, {1.0, 2.18, 0.0}, arm_model());
  mantis_sim::ArmTrajectory tr;
  tr.joint_names = {"shoulder_lift_joint", "elbow_joint"};
  tr.points = {{{1.2, 0.9}, 2.0}};
  dyn.arm().set_trajectory(tr);
  int arm_contacts = 0;
  for (int k = 0; k < 200; ++k) {
    const auto r = dyn.step({0.0, 0.0}, 0.02);
    for (const auto& c : r.contacts) {
      EXPECT_NE(c.body, "base");
      arm_contacts += c.obstacle_id == "desk" ? 1 : 0;
    }
  }
  EXPECT_GT(arm_contacts, 0);
}

TEST(SimDynamics, EndEffectorPressesTheDoorLeverDownAndUnlatches)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  // Base in the room facing the door (-x); the arm's pan axis at (0.874, 1.70). Lifting the
  // straight arm by 1.15 rad puts the effector (0.87 m out) at (0.08, 1.70, 0.985): on the
  // room-side lever (axis at y = 1.62, h = 1.0 m), 0.08 m from its axis, pressing it down.
  mantis_sim::SimDynamics dyn(w, {}, {0.974, 1.52, M_PI}, arm_model());
  mantis_sim::ArmTrajectory tr;
  tr.joint_names = {"shoulder_lift_joint"};
  tr.points = {{{1.15}, 3.0}};
  dyn.arm().set_trajectory(tr);
  bool handle_contact = false;
  double max_lever = 0.0;
  for (int k = 0; k < 250; ++k) {
    const auto r = dyn.step({0.0, 0.0}, 0.02);
    for (const auto& c : r.contacts) {
      handle_contact = handle_contact || (c.obstacle_kind == "door_handle" && c.obstacle_id == "door");
      EXPECT_NE(c.obstacle_kind, "wall") << c.body;
    }
    max_lever = std::max(max_lever, w.doors[0].lever_angle);
  }
  EXPECT_TRUE(handle_contact);
  EXPECT_NEAR(w.doors[0].lever_angle, std::asin((1.025 - (0.63 + 0.87 * std::cos(1.15))) / 0.08), 0.02);
  EXPECT_GT(max_lever, 0.35);
  EXPECT_FALSE(w.doors[0].latched);
}
