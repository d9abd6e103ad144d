<?xml version="1.0"?>
<!-- A 7-DOF arm with the kinematics of a KUKA LBR iiwa 14 (joint origins and limits from its
     public URDF; no meshes, simple inertias). Used to test shellguide on a URDF robot. -->
<robot name="iiwa7_like">
  <link name="base_link"/>
  <link name="link1">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="joint_a1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.1575" rpy="0.0000000000 0.0000000000 0.0000000000"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="300" velocity="1.48"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="joint_a2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.2025" rpy="1.5707963268 0.0000000000 3.1415926536"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="2.09" effort="300" velocity="1.48"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="joint_a3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0.2045 0" rpy="1.5707963268 0.0000000000 3.1415926536"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="300" velocity="1.75"/>
  </joint>
  <link name="link4">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="joint_a4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963268 0.0000000000 0.0000000000"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="2.09" effort="300" velocity="1.31"/>
  </joint>
  <link name="link5">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="joint_a5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5707963268 3.1415926536 0.0000000000"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="300" velocity="2.27"/>
  </joint>
  <link name="link6">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="joint_a6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963268 0.0000000000 0.0000000000"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="2.09" effort="300" velocity="2.36"/>
  </joint>
  <link name="link7">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="joint_a7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0 0.081 0" rpy="-1.5707963268 3.1415926536 0.0000000000"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" effort="300" velocity="2.36"/>
  </joint>
</robot>
