<?xml version="1.0"?>
<!--
  The paper's Section 5 arm (paper-case1, model type two_link_planar_arm) as a URDF, for the
  URDF tools (fj-excite, fj-identify) and the serial_chain model.

  Two uniform aluminium beams in a vertical plane: link 1 1.0 kg, 0.5 m; link 2 0.8 kg, 0.4 m
  (paper-case1.yaml's notes). Gravity acts along -z of base_link. The links lie along x at
  q = 0 and the joints turn about -y, so q1 is link 1's angle up from the horizontal and q2
  link 2's relative to link 1: the angles of two_link_planar_arm.hpp.

  Each beam's centre of mass is at half its length. Its inertia about the centre of mass is a
  flat strip of length l along x and 40 mm along y: ixx = m 0.04^2 / 12, iyy = m l^2 / 12,
  izz = ixx + iyy (on the triangle inequality's bound, as every flat body). Only iyy enters
  the planar dynamics, and it is the paper's m l^2 / 12, so the chain's dynamics are those of
  two_link_planar_arm exactly (fj-identify-proof checks its five parameters).

  Not in this file: K = 100, 80 N m/rad and J = 0.1, 0.05 kg m^2 (set on the model).
  The limits are chosen for excitation, not from a data sheet: +-2.5 rad, 3 rad/s, 20 N m.

  Written by hand for flexjoint. Units: m, rad, kg, kg m^2, N m, rad/s.
-->
<robot name="paper_two_link_arm">
  <link name="base_link"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.000133333333" ixy="0" ixz="0" iyy="0.020833333333" iyz="0" izz="0.020966666667"/>
    </inertial>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="3"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000106666667" ixy="0" ixz="0" iyy="0.010666666667" iyz="0" izz="0.010773333333"/>
    </inertial>
  </link>
</robot>
