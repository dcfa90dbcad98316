<?xml version="1.0"?>
<!-- A 4-joint robot finger without tendons, for tgq's URDF import tests (tests/test_mjcf.py).
     Its tendons live in finger_tendons.toml. Joint origins carry rotations (rpy) and the
     axes are not the links' x, so the DH table has to be built from the axes, not copied. -->
<robot name="tgq_test_finger">
  <link name="palm"/>
  <link name="proximal">
    <inertial><mass value="0.02"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="knuckle">
    <inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="middle">
    <inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="distal">
    <inertial><mass value="0.005"/><inertia ixx="1e-7" iyy="1e-7" izz="1e-7" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="fingertip"/>
  <joint name="abduct" type="revolute">
    <parent link="palm"/><child link="proximal"/>
    <origin xyz="0.01 0.02 0.005" rpy="0.2 -0.1 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="flex1" type="revolute">
    <parent link="proximal"/><child link="knuckle"/>
    <origin xyz="0.002 0.008 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1.6" effort="1" velocity="1"/>
  </joint>
  <joint name="flex2" type="revolute">
    <parent link="knuckle"/><child link="middle"/>
    <origin xyz="0 0.045 0.003" rpy="0.05 0 0"/><axis xyz="0.995 0.0998 0"/>
    <limit lower="0" upper="1.6" effort="1" velocity="1"/>
  </joint>
  <joint name="flex3" type="revolute">
    <parent link="middle"/><child link="distal"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1.4" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_mount" type="fixed">
    <parent link="distal"/><child link="fingertip"/>
    <origin xyz="0 0.022 -0.003" rpy="0 0 0"/>
  </joint>
</robot>
