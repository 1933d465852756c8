<?xml version="1.0"?>
<!-- pedaling: the open tree of the eight-bar linkage (generated; see pedaling.pinocchio_solver.urdf).
     Frame: x forward, y up, z towards the rider's right side; origin at the crank axis. -->
<robot name="pedaling">
  <material name="right"><color rgba="0.85 0.33 0.10 1"/></material>
  <material name="left"><color rgba="0.00 0.45 0.74 1"/></material>
  <material name="crank"><color rgba="0.25 0.25 0.25 1"/></material>
  <link name="ground"/>
  <link name="crank">
    <inertial><origin xyz="0 0 0"/><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.10200000000000001" length="0.01"/></geometry><material name="crank"/></visual>
    <visual><origin xyz="0 0.085000000000000006 0.02" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.012" length="0.17000000000000001"/></geometry><material name="crank"/></visual>
  </link>
  <joint name="crank" type="continuous"><parent link="ground"/><child link="crank"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="pin_R"/>
  <joint name="pin_R_fixed" type="fixed"><parent link="crank"/><child link="pin_R"/><origin xyz="0 0.17000000000000001 0"/></joint>
  <link name="pin_L"/>
  <joint name="pin_L_fixed" type="fixed"><parent link="crank"/><child link="pin_L"/><origin xyz="0 -0.17000000000000001 0"/></joint>
  <link name="thigh_R">
    <inertial><origin xyz="0 0.17289099999999999 0"/><mass value="10.3368"/><inertia ixx="0.19944097" iyy="0.0019944097000000002" izz="0.19944097" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.21110000000000001 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.044999999999999998" length="0.42220000000000002"/></geometry><material name="right"/></visual>
  </link>
  <joint name="hip_R" type="revolute"><parent link="ground"/><child link="thigh_R"/><origin xyz="-0.14999999999999999 0.71074599999999999 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="1e6" velocity="1e3"/></joint>
  <link name="shank_R">
    <inertial><origin xyz="0 0.19351199999999999 0"/><mass value="3.1608999999999998"/><inertia ixx="0.038606069999999999" iyy="0.00038606069999999999" izz="0.038606069999999999" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.22015000000000001 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.035000000000000003" length="0.44030000000000002"/></geometry><material name="right"/></visual>
  </link>
  <joint name="knee_R" type="revolute"><parent link="thigh_R"/><child link="shank_R"/><origin xyz="0 0.42220000000000002 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="1e6" velocity="1e3"/></joint>
  <link name="foot_R">
    <inertial><origin xyz="0 0.084251999999999994 0"/><mass value="1.0001"/><inertia ixx="0.00440033" iyy="4.4003299999999999e-05" izz="0.00440033" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.084251999999999994 0" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.025000000000000001" length="0.16850399999999999"/></geometry><material name="right"/></visual>
  </link>
  <joint name="ankle_R" type="revolute"><parent link="shank_R"/><child link="foot_R"/><origin xyz="0 0.44030000000000002 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="1e6" velocity="1e3"/></joint>
  <link name="spindle_R"/>
  <joint name="spindle_R_fixed" type="fixed"><parent link="foot_R"/><child link="spindle_R"/><origin xyz="0 0.16850399999999999 0"/></joint>
  <link name="thigh_L">
    <inertial><origin xyz="0 0.17289099999999999 0"/><mass value="10.3368"/><inertia ixx="0.19944097" iyy="0.0019944097000000002" izz="0.19944097" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.21110000000000001 -0.12" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.044999999999999998" length="0.42220000000000002"/></geometry><material name="left"/></visual>
  </link>
  <joint name="hip_L" type="revolute"><parent link="ground"/><child link="thigh_L"/><origin xyz="-0.14999999999999999 0.71074599999999999 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="1e6" velocity="1e3"/></joint>
  <link name="shank_L">
    <inertial><origin xyz="0 0.19351199999999999 0"/><mass value="3.1608999999999998"/><inertia ixx="0.038606069999999999" iyy="0.00038606069999999999" izz="0.038606069999999999" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.22015000000000001 -0.12" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.035000000000000003" length="0.44030000000000002"/></geometry><material name="left"/></visual>
  </link>
  <joint name="knee_L" type="revolute"><parent link="thigh_L"/><child link="shank_L"/><origin xyz="0 0.42220000000000002 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="1e6" velocity="1e3"/></joint>
  <link name="foot_L">
    <inertial><origin xyz="0 0.084251999999999994 0"/><mass value="1.0001"/><inertia ixx="0.00440033" iyy="4.4003299999999999e-05" izz="0.00440033" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0.084251999999999994 -0.12" rpy="-1.5707963267948966 0 0"/><geometry><cylinder radius="0.025000000000000001" length="0.16850399999999999"/></geometry><material name="left"/></visual>
  </link>
  <joint name="ankle_L" type="revolute"><parent link="shank_L"/><child link="foot_L"/><origin xyz="0 0.44030000000000002 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="1e6" velocity="1e3"/></joint>
  <link name="spindle_L"/>
  <joint name="spindle_L_fixed" type="fixed"><parent link="foot_L"/><child link="spindle_L"/><origin xyz="0 0.16850399999999999 0"/></joint>
</robot>
