<?xml version="1.0"?>
<!-- A 7-dof arm for the Python binding's tests: revolute joints about z and
     y (one origin turned by rpy, one continuous wrist joint), a fixed tool
     frame, inertials and primitive collision shapes. -->
<robot name="arm7">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="4.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.3 0.3 0.1"/></geometry></collision>
  </link>
  <link name="link1">
    <inertial><origin xyz="0 0 -0.08"/><mass value="3.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.18"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <link name="link2">
    <inertial><origin xyz="0 0.02 0.1"/><mass value="2.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.16"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision>
  </link>
  <link name="link3">
    <inertial><origin xyz="0.04 0 0"/><mass value="2.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="link4">
    <inertial><origin xyz="0 0 0.15"/><mass value="2.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.04 0 0.2"/><geometry><capsule radius="0.045" length="0.2"/></geometry></collision>
  </link>
  <link name="link5">
    <inertial><origin xyz="0 0 -0.05"/><mass value="1.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="link6">
    <inertial><origin xyz="0.04 0 0"/><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.044 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="link7">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tool">
    <collision><origin xyz="0 0 -0.03"/><geometry><box size="0.04 0.16 0.06"/></geometry></collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" velocity="2.1" effort="87"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.7" upper="1.7" velocity="2.1" effort="87"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.316" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" velocity="2.1" effort="87"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.0825 0 0" rpy="0 0 0.3"/><axis xyz="0 -1 0"/>
    <limit lower="-3.0" upper="-0.07" velocity="2.1" effort="87"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="-0.0825 0 0.384" rpy="0 0 -0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" velocity="2.6" effort="12"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.0175" upper="3.75" velocity="2.6" effort="12"/>
  </joint>
  <joint name="joint7" type="continuous">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0.088 0 0" rpy="3.14159265358979 0 0"/><axis xyz="0 0 1"/>
    <limit velocity="2.6" effort="12"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link7"/><child link="tool"/>
    <origin xyz="0 0 0.107" rpy="0 0 -0.785398163397"/>
  </joint>
</robot>
