<?xml version="1"?>
<!-- PUMA 762, written from the standard Denavit-Hartenberg table in
     iras/kinematics/model.py (DH_D, DH_A, DH_ALPHA; lengths 650 / 190 / 600 mm, see
     docs/kinematics.md for sources and confidence). Frame of link i: DH frame i-1 turned
     by joint i about its z axis; joint i+1 sits at Tz(d_i) Tx(a_i) Rx(alpha_i) in it.
     d6 = 0 in the arm; the flange is a fixed joint 0.125 m along z of link6.
     Collision shapes are simple boxes and cylinders (metres), read by
     iras/kinematics/collision.py. No inertias: the model is kinematic only; the
     effort and velocity attributes are required by URDF and not used. -->
<robot name="puma762">
  <link name="base_link"/>
  <link name="link1">
    <collision name="trunk">
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.3"/></geometry>
    </collision>
    <collision name="shoulder">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.13" length="0.26"/></geometry>
    </collision>
  </link>
  <link name="link2">
    <collision name="upper_arm">
      <origin xyz="0.325 0 0" rpy="0 0 0"/>
      <geometry><box size="0.85 0.18 0.16"/></geometry>
    </collision>
  </link>
  <link name="link3">
    <collision name="elbow">
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.19"/></geometry>
    </collision>
    <collision name="forearm">
      <origin xyz="0 0.2 0.19" rpy="0 0 0"/>
      <geometry><box size="0.14 0.64 0.14"/></geometry>
    </collision>
  </link>
  <link name="link4">
    <collision name="forearm_end">
      <origin xyz="0 0 0.54" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="link5">
    <collision name="wrist">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.11"/></geometry>
    </collision>
  </link>
  <link name="link6">
    <collision name="flange_stub">
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
    </collision>
  </link>
  <link name="flange"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="0" velocity="1"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.3490658503988659" upper="3.490658503988659" effort="0" velocity="1"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.65 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" effort="0" velocity="1"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.19" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="0" velocity="1"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.6" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="0" velocity="1"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="0" velocity="1"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
    <origin xyz="0 0 0.125" rpy="0 0 0"/>
  </joint>
</robot>
