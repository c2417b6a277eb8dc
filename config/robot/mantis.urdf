<?xml version="1.0"?>
<!-- Mantis mobile manipulator: differential-drive base (base_link, on the floor) with a
     6-DOF arm (shoulder pan/lift, elbow, wrist roll/pitch, tool roll) ending in ee_link.
     Frames REP-103 (x forward, y left, z up), metres, radians. At zero joint angles the arm
     points straight up. Joint limits: position [rad], velocity [rad/s], effort [N m].
     Acceleration limits are not part of URDF: see mantis_sim::ArmControllerParams.
     Collision shapes are simple cylinders and boxes (read by mantis_sim::ArmModel). -->
<robot name="mantis">
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="0.4"/></geometry>
    </visual>
  </link>

  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="arm_base_link"/>
    <origin xyz="0.10 -0.18 0.45" rpy="0 0 0"/>
  </joint>
  <link name="arm_base_link">
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="arm_base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="1.5" effort="80"/>
  </joint>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.10"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="1.2" effort="80"/>
  </joint>
  <link name="upper_arm_link">
    <collision>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.35"/></geometry>
    </collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="1.5" effort="40"/>
  </joint>
  <link name="forearm_link">
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.30"/></geometry>
    </collision>
  </link>

  <joint name="wrist_roll_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_roll_link"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.0" effort="12"/>
  </joint>
  <link name="wrist_roll_link">
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="wrist_pitch_joint" type="revolute">
    <parent link="wrist_roll_link"/>
    <child link="wrist_pitch_link"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.0" effort="12"/>
  </joint>
  <link name="wrist_pitch_link">
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="tool_roll_joint" type="revolute">
    <parent link="wrist_pitch_link"/>
    <child link="tool_link"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.5" effort="6"/>
  </joint>
  <link name="tool_link">
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.06 0.04 0.10"/></geometry>
    </collision>
  </link>

  <joint name="ee_joint" type="fixed">
    <parent link="tool_link"/>
    <child link="ee_link"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/>
  </joint>
  <link name="ee_link"/>
</robot>
