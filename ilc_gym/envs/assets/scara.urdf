<?xml version="1.0"?>
<!--
  A 4-axis SCARA manipulator in the spirit of the SEIKO TT3000 (paper 000, Sec. IV):
  shoulder and elbow revolute about vertical axes (links 0.35 m and 0.30 m), a vertical
  prismatic quill and a revolute wrist at the bottom of the quill. SI units throughout.

  Inertial values are those of the drawn solids (uniform boxes and cylinders):
    box a x b x c, mass m:  Ixx = m(b^2+c^2)/12, Iyy = m(a^2+c^2)/12, Izz = m(a^2+b^2)/12
    cylinder r, length L:   Ixx = Iyy = m(3r^2+L^2)/12, Izz = m r^2/2
  With the arm stretched (home, all joints 0) the shoulder sees about 1.05 kg m^2 and the
  elbow about 0.155 kg m^2; the quill moves 1.1 kg (quill + tool).
  Joint damping is the viscous friction of the drive (N m s/rad, N s/m). Effort limits are
  the drives' peak torques/force; the environment enforces them (pybullet's torque mode does
  not).
-->
<robot name="ilc_scara">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="arm_white"><color rgba="0.92 0.92 0.90 1"/></material>
  <material name="quill_steel"><color rgba="0.70 0.72 0.75 1"/></material>
  <material name="tool_orange"><color rgba="0.95 0.55 0.10 1"/></material>

  <!-- pedestal, fixed to the world; the shoulder axis is 0.40 m above the floor -->
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="20.0"/>
      <inertia ixx="0.2987" ixy="0" ixz="0" iyy="0.2987" iyz="0" izz="0.064"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2"/>
      <geometry><cylinder radius="0.08" length="0.40"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <!-- arm 1: box 0.35 x 0.10 x 0.06 m, 3.0 kg -->
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm1"/>
    <origin xyz="0 0 0.40"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.53" upper="2.53" effort="100.0" velocity="3.5"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="arm1">
    <inertial>
      <origin xyz="0.175 0 0.03"/>
      <mass value="3.0"/>
      <inertia ixx="0.0034" ixy="0" ixz="0" iyy="0.0315" iyz="0" izz="0.0331"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0.03"/>
      <geometry><box size="0.35 0.10 0.06"/></geometry>
      <material name="arm_white"/>
    </visual>
  </link>

  <!-- arm 2: box 0.30 x 0.08 x 0.05 m, 1.8 kg, on top of arm 1 -->
  <joint name="elbow" type="revolute">
    <parent link="arm1"/>
    <child link="arm2"/>
    <origin xyz="0.35 0 0.06"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.53" upper="2.53" effort="60.0" velocity="6.0"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="arm2">
    <inertial>
      <origin xyz="0.15 0 0.025"/>
      <mass value="1.8"/>
      <inertia ixx="0.001335" ixy="0" ixz="0" iyy="0.013875" iyz="0" izz="0.01446"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0.025"/>
      <geometry><box size="0.30 0.08 0.05"/></geometry>
      <material name="arm_white"/>
    </visual>
  </link>

  <!-- quill: cylinder r 0.02 m, length 0.30 m, 0.7 kg; positive stroke is up -->
  <joint name="quill" type="prismatic">
    <parent link="arm2"/>
    <child link="quill"/>
    <origin xyz="0.30 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.075" upper="0.075" effort="150.0" velocity="1.0"/>
    <dynamics damping="5.0" friction="0.0"/>
  </joint>
  <link name="quill">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.00532" ixy="0" ixz="0" iyy="0.00532" iyz="0" izz="0.00014"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.30"/></geometry>
      <material name="quill_steel"/>
    </visual>
  </link>

  <!-- wrist and tool: box 0.12 x 0.04 x 0.04 m, 0.4 kg, under the quill -->
  <joint name="wrist" type="revolute">
    <parent link="quill"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.15"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28" upper="6.28" effort="5.0" velocity="10.0"/>
    <dynamics damping="0.01" friction="0.0"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 -0.02"/>
      <mass value="0.4"/>
      <inertia ixx="0.0001067" ixy="0" ixz="0" iyy="0.000533" iyz="0" izz="0.000533"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.02"/>
      <geometry><box size="0.12 0.04 0.04"/></geometry>
      <material name="tool_orange"/>
    </visual>
  </link>
</robot>
