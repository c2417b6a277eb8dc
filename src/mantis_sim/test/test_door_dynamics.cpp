// Door dynamics: latch, lock, lever, damping, stops, coupling with the base, world fields.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "mantis_sim/base.hpp"
#include "mantis_sim/door_dynamics.hpp"
#include "mantis_sim/objects.hpp"
#include "mantis_sim/renderer.hpp"
#include "mantis_sim/world_yaml.hpp"
#include "test_worlds.hpp"

using mantis_sim::DoorDynamics;

namespace
{
// Test door (test_worlds.hpp): hinge at (0, 2.445), closed leaf along -y to (0, 1.555), opening
// towards +x (into the room); pushed from the outside (x < 0). Lever axis at y = 1.62, h = 1.0 m.
const Eigen::Vector3d kPushPoint(-0.02, 1.6, 1.0);  // 0.845 m from the hinge
const Eigen::Vector3d kRoomLeverTip(0.08, 1.72, 1.0);  // 0.1 m from the lever axis, towards the hinge

void push(DoorDynamics& doors, double newtons, double seconds, double dt = 0.02)
{
  for (int k = 0; k < static_cast<int>(std::lround(seconds / dt)); ++k) {
    doors.apply_leaf_force(0, kPushPoint, {newtons, 0.0, 0.0});
    doors.step(dt);
  }
}

/// Angle after a constant torque tau from rest for t seconds (I theta'' = tau - b theta').
double analytic_angle(double tau, double I, double b, double t)
{
  return tau / b * (t - I / b * (1.0 - std::exp(-b * t / I)));
}
}  // namespace

TEST(DoorDynamics, LatchedDoorDoesNotOpenWhenPushed)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  DoorDynamics doors(w);
  push(doors, 80.0, 2.0);
  EXPECT_EQ(w.doors[0].open_angle, 0.0);
  EXPECT_EQ(doors.state(0).velocity, 0.0);
  EXPECT_TRUE(doors.state(0).held);
  EXPECT_TRUE(w.doors[0].latched);
  EXPECT_NEAR(doors.state(0).applied_torque, 80.0 * 0.845, 1e-9);
}

TEST(DoorDynamics, PressingTheLeverBeyondTheThresholdAndPushingOpens)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  DoorDynamics doors(w);
  // 5 N at 0.1 m = 0.5 N m against the 2.5 N m/rad spring: 0.2 rad, below the 0.35 rad release.
  doors.apply_handle_force(0, kRoomLeverTip, {0, 0, -5.0});
  doors.apply_leaf_force(0, kPushPoint, {40.0, 0, 0});
  doors.step(0.02);
  EXPECT_NEAR(w.doors[0].lever_angle, 0.2, 1e-9);
  EXPECT_TRUE(w.doors[0].latched);
  EXPECT_EQ(w.doors[0].open_angle, 0.0);
  // 15 N: 0.6 rad, the latch is withdrawn; the lever springs back when let go.
  doors.apply_handle_force(0, kRoomLeverTip, {0, 0, -15.0});
  doors.step(0.02);
  EXPECT_NEAR(w.doors[0].lever_angle, 0.6, 1e-9);
  EXPECT_FALSE(w.doors[0].latched);
  push(doors, 20.0, 1.0);
  EXPECT_EQ(w.doors[0].lever_angle, 0.0);
  EXPECT_GT(w.doors[0].open_angle, 0.3);
  EXPECT_GT(doors.state(0).velocity, 0.0);
  EXPECT_FALSE(doors.state(0).held);
}

TEST(DoorDynamics, AnUpwardForceDoesNotTurnTheLever)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  DoorDynamics doors(w);
  doors.apply_handle_force(0, kRoomLeverTip, {0, 0, 30.0});
  doors.step(0.02);
  EXPECT_EQ(w.doors[0].lever_angle, 0.0);
  EXPECT_TRUE(w.doors[0].latched);
}

TEST(DoorDynamics, CommandedPressUnlatches)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  DoorDynamics doors(w);
  doors.command_lever(0, 0.3);
  doors.step(0.02);
  EXPECT_TRUE(w.doors[0].latched);
  doors.command_lever(0, 0.4);
  doors.step(0.02);
  EXPECT_FALSE(w.doors[0].latched);
  EXPECT_NEAR(w.doors[0].lever_angle, 0.4, 1e-12);
  doors.command_lever(0, 0.0);
  doors.step(0.02);
  EXPECT_EQ(w.doors[0].lever_angle, 0.0);
  EXPECT_FALSE(w.doors[0].latched);  // no closer spring: it does not re-latch
  EXPECT_THROW(doors.command_lever(0, 0.9), std::invalid_argument);
  EXPECT_THROW(doors.command_lever(1, 0.1), std::out_of_range);
}

TEST(DoorDynamics, LockedDoorNeverOpens)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  w.doors[0].locked = true;
  DoorDynamics doors(w);
  for (int k = 0; k < 100; ++k) {
    doors.apply_handle_force(0, kRoomLeverTip, {0, 0, -40.0});
    doors.apply_leaf_force(0, kPushPoint, {200.0, 0, 0});
    doors.step(0.02);
  }
  EXPECT_NEAR(w.doors[0].lever_angle, mantis_sim::kMaxLeverAngle, 1e-12);
  EXPECT_EQ(w.doors[0].open_angle, 0.0);
  EXPECT_TRUE(w.doors[0].latched);
  EXPECT_TRUE(doors.state(0).held);
  EXPECT_FALSE(doors.push_to(0, 0.3, 0.1));
}

TEST(DoorDynamics, SwingFollowsTheDampedRigidBodyModel)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(false);
  DoorDynamics doors(w);
  const double I = doors.inertia(0);
  EXPECT_NEAR(I, 25.0 * 0.89 * 0.89 / 3.0, 1e-12);
  const double b = w.doors[0].hinge_damping;
  const double tau = 4.0 * 0.845;
  push(doors, 4.0, 1.0);
  EXPECT_NEAR(w.doors[0].open_angle, analytic_angle(tau, I, b, 1.0), 2e-3);
  const double omega = tau / b * (1.0 - std::exp(-b / I));
  EXPECT_NEAR(doors.state(0).velocity, omega, 2e-3);
  // Let go: it coasts and the damping stops it omega * I / b further on.
  const double expected_rest = analytic_angle(tau, I, b, 1.0) + omega * I / b;
  for (int k = 0; k < 1000; ++k) {
    doors.step(0.02);
  }
  EXPECT_NEAR(w.doors[0].open_angle, expected_rest, 3e-3);
  EXPECT_LT(std::abs(doors.state(0).velocity), 1e-6);
}

TEST(DoorDynamics, StopsAtTheFrameAndTheWall)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(false);
  DoorDynamics doors(w);
  // Pulling from the push side (force towards -x) does not move the closed leaf through the frame.
  for (int k = 0; k < 50; ++k) {
    doors.apply_leaf_force(0, kPushPoint, {-50.0, 0, 0});
    doors.step(0.02);
  }
  EXPECT_EQ(w.doors[0].open_angle, 0.0);
  EXPECT_EQ(doors.state(0).velocity, 0.0);
  push(doors, 200.0, 3.0);
  EXPECT_DOUBLE_EQ(w.doors[0].open_angle, M_PI / 2);
  EXPECT_LE(doors.state(0).velocity, 0.0);
}

TEST(DoorDynamics, LeafStopsAtABlocker)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(false);
  DoorDynamics doors(w);
  doors.set_leaf_blocker([](size_t, double angle) { return angle > 0.2; });
  push(doors, 100.0, 2.0);
  EXPECT_LE(w.doors[0].open_angle, 0.2);
  EXPECT_GT(w.doors[0].open_angle, 0.19);
}

TEST(DoorDynamics, SameInputsSameTrajectory)
{
  auto run = []() {
    mantis_sim::World w = mantis_sim::test::room_with_door(true);
    DoorDynamics doors(w);
    std::vector<double> angles;
    for (int k = 0; k < 200; ++k) {
      if (k > 20 && k < 40) {
        doors.apply_handle_force(0, kRoomLeverTip, {0, 0, -12.0});
      }
      doors.apply_leaf_force(0, kPushPoint, {k < 100 ? 15.0 : 0.0, 0, 0});
      doors.step(0.0133);  // not a multiple of the fixed step: the remainder carries over
      angles.push_back(w.doors[0].open_angle);
    }
    return angles;
  };
  const auto a = run();
  EXPECT_EQ(a, run());
  EXPECT_GT(a.back(), 0.1);
}

TEST(DoorDynamics, BadInputsAreRejected)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  EXPECT_THROW(DoorDynamics(w, mantis_sim::DoorDynamicsParams{0.0}), std::invalid_argument);
  DoorDynamics doors(w);
  EXPECT_THROW(doors.step(0.0), std::invalid_argument);
  EXPECT_THROW(doors.apply_leaf_force(2, kPushPoint, {1, 0, 0}), std::out_of_range);
  EXPECT_THROW(doors.apply_leaf_force(0, kPushPoint, {NAN, 0, 0}), std::invalid_argument);
  EXPECT_THROW(doors.lever_geometry(0, 0.5), std::invalid_argument);
}

TEST(DoorDynamics, LeverGeometryMatchesTheRenderedHandle)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  DoorDynamics doors(w);
  const auto lg = doors.lever_geometry(0, 1.0);
  EXPECT_NEAR((lg.pivot - Eigen::Vector3d(0.08, 1.62, 1.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((lg.direction - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-9);
  // The renderer's handle lies under the lever tip.
  mantis_sim::Renderer r(w);
  const Eigen::Vector3d tip = lg.pivot + lg.direction * (lg.length - 0.01);
  const auto hit = r.cast_ray(tip + Eigen::Vector3d(0, 0, 0.2), {0, 0, -1});
  ASSERT_TRUE(hit.hit);
  EXPECT_EQ(hit.class_id, mantis_sim::kClassDoorHandle);
  EXPECT_NEAR(hit.point.z(), 1.0 + lg.radius, 2e-3);
}

TEST(DoorDynamics, BaseStopsAtAClosedDoorAndPushesAnUnlatchedOneOpen)
{
  for (bool latched : {true, false}) {
    mantis_sim::World w = mantis_sim::test::room_with_door(latched);
    DoorDynamics doors(w);
    mantis_sim::DiffDriveBase base(w, mantis_sim::BaseParams{}, {-1.5, 2.0, 0.0});
    base.set_door_dynamics(&doors);
    doors.set_leaf_blocker([&](size_t i, double a) { return base.leaf_blocked(i, a); });
    bool contact = false;
    double max_velocity = 0.0;
    for (int i = 0; i < 60; ++i) {
      const auto r = base.step({0.4, 0.0}, 0.1);
      doors.step(0.1);
      max_velocity = std::max(max_velocity, doors.state(0).velocity);
      if (r.contact) {
        contact = true;
        EXPECT_EQ(r.contact_kind, "door");
        EXPECT_EQ(r.contact_id, "door");
        break;
      }
    }
    if (latched) {
      EXPECT_TRUE(contact);
      EXPECT_EQ(w.doors[0].open_angle, 0.0);
      EXPECT_LT(base.pose().x, -0.02 - 0.29);
    } else {
      EXPECT_FALSE(contact);
      EXPECT_GT(base.pose().x, 0.5);
      EXPECT_GT(w.doors[0].open_angle, 0.5);
      EXPECT_GT(max_velocity, 0.1);  // the push gave the leaf momentum
    }
  }
}

TEST(DoorDynamics, WorldFieldsParseRoundTripAndRejectBadValues)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  const std::string plain = mantis_sim::world_to_yaml(w);
  EXPECT_EQ(plain.find("hinge_damping"), std::string::npos);  // defaults are not written
  w.doors[0].mass = 40.0;
  w.doors[0].hinge_damping = 12.5;
  w.doors[0].latch_release_angle = 0.5;
  w.doors[0].handle.stiffness = 4.0;
  const mantis_sim::World back = mantis_sim::parse_world(mantis_sim::world_to_yaml(w), "round_trip");
  EXPECT_EQ(back.doors[0].mass, 40.0);
  EXPECT_EQ(back.doors[0].hinge_damping, 12.5);
  EXPECT_EQ(back.doors[0].latch_release_angle, 0.5);
  EXPECT_EQ(back.doors[0].handle.stiffness, 4.0);
  std::string bad = mantis_sim::world_to_yaml(w);
  bad.replace(bad.find("hinge_damping: 12.5"), 19, "hinge_damping: -1");
  try {
    mantis_sim::parse_world(bad, "bad.yaml");
    FAIL() << "negative damping accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("doors[0].hinge_damping"), std::string::npos) << e.what();
  }
}

TEST(DoorDynamics, ClosedDoorsLeaveImagesUnchanged)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(false);
  mantis_sim::Renderer before(w);
  DoorDynamics doors(w);
  doors.step(1.0);  // nothing applied: the closed doors stay as they were
  EXPECT_TRUE(doors.changed_doors().empty());
  mantis_sim::Renderer after(w);
  const Eigen::Isometry3d T = mantis_sim::base_pose_to_isometry(1.5, 2.0, M_PI) *
                              mantis_sim::CameraMount{}.T_base_camera();
  const auto a = before.render(mantis_sim::CameraIntrinsics{}, T);
  const auto b = after.render(mantis_sim::CameraIntrinsics{}, T);
  EXPECT_EQ(cv::norm(a.rgb, b.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(std::memcmp(a.depth.data, b.depth.data, a.depth.total() * a.depth.elemSize()), 0);
}

TEST(DoorDynamics, EffectorPressesTheLeverAndPushesTheLeaf)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  DoorDynamics doors(w);
  const double r = 0.015;
  // Resting on the room-side lever 0.1 m from its axis: sin(theta) = (1.0 + 0.01 + r - z) / 0.1.
  auto c = doors.effector_contact({0.08, 1.72, 1.0}, r, 0.02);
  EXPECT_EQ(c.door, 0);
  EXPECT_TRUE(c.on_lever);
  EXPECT_NEAR(c.lever_angle, std::asin(0.25), 1e-9);
  doors.step(0.02);
  EXPECT_NEAR(w.doors[0].lever_angle, std::asin(0.25), 1e-9);
  EXPECT_TRUE(w.doors[0].latched);  // 0.25 rad < 0.35 rad
  // The effector pushing the leaf from outside while latched: nothing moves.
  const Eigen::Vector3d on_leaf(-0.03, 1.7, 1.0);  // face at x = -0.02; 5 mm into the leaf
  c = doors.effector_contact(on_leaf, r, 0.02);
  EXPECT_TRUE(c.on_leaf);
  EXPECT_FALSE(c.pushed);
  doors.step(0.02);
  EXPECT_EQ(w.doors[0].open_angle, 0.0);
  // Press further down (0.65 rad): the latch is withdrawn; the lever springs back when left.
  c = doors.effector_contact({0.08, 1.72, 0.96}, r, 0.02);
  EXPECT_NEAR(c.lever_angle, std::asin(0.65), 1e-9);
  doors.step(0.02);
  EXPECT_FALSE(w.doors[0].latched);
  doors.step(0.02);
  EXPECT_EQ(w.doors[0].lever_angle, 0.0);
  // Now the push opens the leaf just enough to clear the sphere.
  c = doors.effector_contact(on_leaf, r, 0.02);
  EXPECT_TRUE(c.pushed);
  const double rho = std::hypot(0.745, 0.03);
  EXPECT_NEAR(w.doors[0].open_angle, std::asin((0.02 + r) / rho) - std::atan2(0.03, 0.745), 1e-9);
  // From the room side the effector would pull: no push.
  mantis_sim::World w2 = mantis_sim::test::room_with_door(false);
  DoorDynamics doors2(w2);
  c = doors2.effector_contact({0.03, 1.7, 1.0}, r, 0.02);
  EXPECT_FALSE(c.pushed);
  EXPECT_EQ(w2.doors[0].open_angle, 0.0);
  // Far away: no contact.
  EXPECT_EQ(doors2.effector_contact({1.0, 1.0, 1.0}, r, 0.02).door, -1);
}
