<?xml version="1.0"?>
<!--
  imp_arm5: a 5-DoF WidowX-class arm (waist, shoulder, elbow, wrist pitch, wrist roll) with an
  L-shaped tool whose axis is perpendicular to the wrist-roll axis, so that roll tilts the tool
  sideways and the tool axis can point along any surface normal of the experiment's hemisphere.

  The single source of truth for the arm: the target parses it into its fixed-size model and the
  simulator loads it into MuJoCo. Units: metres, kilograms, radians, newton-metres.
  Servos: Dynamixel MX-64-class (6.0 N·m stall, 6.6 rad/s) on waist, shoulder and elbow,
  MX-28-class (2.5 N·m, 5.8 rad/s) on the wrist. At q = 0 the upper arm is vertical, the forearm
  points along +x and the tool points down (-z).

  The tool frame `tool_tip`: origin at the tip, z along the tool (pointing out of the tip, into a
  surface the tool presses on), x forward.
-->
<robot name="imp_arm5">
  <mujoco>
    <compiler fusestatic="false" discardvisual="true" balanceinertia="false"/>
  </mujoco>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.8"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0016"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.03"/>
      <geometry><cylinder radius="0.06" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="waist" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.072" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="6.0" velocity="6.6"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>

  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.20"/>
      <inertia ixx="0.00012" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.00010"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02"/>
      <geometry><cylinder radius="0.03" length="0.04"/></geometry>
    </collision>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" effort="6.0" velocity="6.6"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>

  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0.012 0 0.10"/>
      <mass value="0.25"/>
      <inertia ixx="0.00090" ixy="0" ixz="0" iyy="0.00092" iyz="0" izz="0.00008"/>
    </inertial>
    <collision>
      <origin xyz="0.015 0 0.10" rpy="0 0.149 0"/>
      <geometry><cylinder radius="0.022" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.03 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="1.9" effort="6.0" velocity="6.6"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>

  <link name="forearm_link">
    <inertial>
      <origin xyz="0.10 0 0"/>
      <mass value="0.18"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.00062" iyz="0" izz="0.00062"/>
    </inertial>
    <collision>
      <origin xyz="0.10 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.018" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_link"/>
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.03" friction="0.01"/>
  </joint>

  <link name="wrist_link">
    <inertial>
      <origin xyz="0.025 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/>
    </inertial>
    <collision>
      <origin xyz="0.025 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.018" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="wrist_roll" type="revolute">
    <parent link="wrist_link"/>
    <child link="tool_link"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.6" upper="2.6" effort="2.5" velocity="5.8"/>
    <dynamics damping="0.03" friction="0.01"/>
  </joint>

  <link name="tool_link">
    <inertial>
      <origin xyz="0.03 0 -0.03"/>
      <mass value="0.08"/>
      <inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00005" iyz="0" izz="0.00003"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.04"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="tool_link"/>
    <child link="tool_tip"/>
    <origin xyz="0.04 0 -0.06" rpy="3.141592653589793 0 0"/>
  </joint>

  <link name="tool_tip">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="1e-8"/>
    </inertial>
  </link>
</robot>
