<?xml version="1.0"?>
<!--
  ABB YuMi (IRB 14000) on a Clearpath Ridgeback, kinematics for taskstack.
  Written from the manufacturers' published kinematic numbers; every
  joint transform is Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll) Rot(axis, q).
  Arm joints follow the serial order 1, 2, 7, 3, 4, 5, 6 (ABB axis 7 is the
  third joint of the chain). base_link is 0.026 m above the floor.
  Collision boxes: chassis (floor to top plate) and pedestal, in base_link;
  the YuMi torso box, in yumi_body. Arm shapes (capsules) are kept in code.
  No meshes are referenced.
-->
<robot name="yumi_ridgeback">
  <link name="base_link">
    <collision name="chassis">
      <origin xyz="0 0 0.127" rpy="0 0 0"/>
      <geometry><box size="0.96 0.793 0.306"/></geometry>
    </collision>
    <collision name="pedestal">
      <origin xyz="0.15 0 0.355" rpy="0 0 0"/>
      <geometry><box size="0.5 0.4 0.15"/></geometry>
    </collision>
  </link>
  <link name="lidar_front"/>
  <joint name="lidar_front_joint" type="fixed">
    <origin xyz="0.3932 0 0.233" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="lidar_front"/>
  </joint>
  <link name="lidar_rear"/>
  <joint name="lidar_rear_joint" type="fixed">
    <origin xyz="-0.3932 0 0.233" rpy="0 0 3.141592653589793"/>
    <parent link="base_link"/>
    <child link="lidar_rear"/>
  </joint>
  <link name="yumi_body">
    <collision name="torso">
      <origin xyz="-0.1129 0 0.18545" rpy="0 0 0"/>
      <geometry><box size="0.4956 0.3994 0.5709"/></geometry>
    </collision>
  </link>
  <joint name="yumi_base_joint" type="fixed">
    <origin xyz="0.26 0 0.53" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="yumi_body"/>
  </joint>
  <link name="yumi_link_1_r"/>
  <joint name="yumi_joint_1_r" type="revolute">
    <origin xyz="0.05355 -0.0725 0.41492" rpy="-0.9795 -0.5682 -2.3155"/>
    <parent link="yumi_body"/>
    <child link="yumi_link_1_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.94088" upper="2.94088" effort="300" velocity="3.1416"/>
  </joint>
  <link name="yumi_link_2_r"/>
  <joint name="yumi_joint_2_r" type="revolute">
    <origin xyz="0.03 0 0.1" rpy="1.57079632679 0 0"/>
    <parent link="yumi_link_1_r"/>
    <child link="yumi_link_2_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.504547" upper="0.759218" effort="300" velocity="3.1416"/>
  </joint>
  <link name="yumi_link_3_r"/>
  <joint name="yumi_joint_7_r" type="revolute">
    <origin xyz="-0.03 0.17283 0" rpy="-1.57079632679 0 0"/>
    <parent link="yumi_link_2_r"/>
    <child link="yumi_link_3_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.94088" upper="2.94088" effort="300" velocity="3.1416"/>
  </joint>
  <link name="yumi_link_4_r"/>
  <joint name="yumi_joint_3_r" type="revolute">
    <origin xyz="-0.04188 0 0.07873" rpy="1.57079632679 -1.57079632679 0"/>
    <parent link="yumi_link_3_r"/>
    <child link="yumi_link_4_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.155482" upper="1.396263" effort="300" velocity="3.1416"/>
  </joint>
  <link name="yumi_link_5_r"/>
  <joint name="yumi_joint_4_r" type="revolute">
    <origin xyz="0.0405 0.16461 0" rpy="-1.57079632679 0 0"/>
    <parent link="yumi_link_4_r"/>
    <child link="yumi_link_5_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-5.061455" upper="5.061455" effort="300" velocity="6.9813"/>
  </joint>
  <link name="yumi_link_6_r"/>
  <joint name="yumi_joint_5_r" type="revolute">
    <origin xyz="-0.027 0 0.10039" rpy="1.57079632679 0 0"/>
    <parent link="yumi_link_5_r"/>
    <child link="yumi_link_6_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="2.408554" effort="300" velocity="6.9813"/>
  </joint>
  <link name="yumi_link_7_r"/>
  <joint name="yumi_joint_6_r" type="revolute">
    <origin xyz="0.027 0.029 0" rpy="-1.57079632679 0 0"/>
    <parent link="yumi_link_6_r"/>
    <child link="yumi_link_7_r"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.996804" upper="3.996804" effort="300" velocity="6.9813"/>
  </joint>
  <link name="gripper_r_base"/>
  <joint name="gripper_r_base_joint" type="fixed">
    <origin xyz="0 0 0.007" rpy="0 0 3.141592653589793"/>
    <parent link="yumi_link_7_r"/>
    <child link="gripper_r_base"/>
  </joint>
  <link name="gripper_r_finger_r"/>
  <joint name="gripper_r_joint" type="prismatic">
    <origin xyz="0 -0.0065 0.0837" rpy="0 0 0"/>
    <parent link="gripper_r_base"/>
    <child link="gripper_r_finger_r"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.025" effort="20" velocity="2"/>
  </joint>
  <link name="gripper_r_finger_l"/>
  <joint name="gripper_r_joint_m" type="prismatic">
    <origin xyz="0 0.0065 0.0837" rpy="0 0 3.141592653589793"/>
    <parent link="gripper_r_base"/>
    <child link="gripper_r_finger_l"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.025" effort="20" velocity="2"/>
    <mimic joint="gripper_r_joint"/>
  </joint>
  <link name="yumi_tcp_r"/>
  <joint name="yumi_tcp_r_joint" type="fixed">
    <origin xyz="0 0 0.1212" rpy="0 0 0"/>
    <parent link="yumi_link_7_r"/>
    <child link="yumi_tcp_r"/>
  </joint>
  <link name="yumi_link_1_l"/>
  <joint name="yumi_joint_1_l" type="revolute">
    <origin xyz="0.05355 0.0725 0.41492" rpy="0.9781 -0.5716 2.318"/>
    <parent link="yumi_body"/>
    <child link="yumi_link_1_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.94088" upper="2.94088" effort="300" velocity="3.1416"/>
  </joint>
  <link name="yumi_link_2_l"/>
  <joint name="yumi_joint_2_l" type="revolute">
    <origin xyz="0.03 0 0.1" rpy="1.57079632679 0 0"/>
    <parent link="yumi_link_1_l"/>
    <child link="yumi_link_2_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.504547" upper="0.759218" effort="300" velocity="3.1416"/>
  </joint>
  <link name="yumi_link_3_l"/>
  <joint name="yumi_joint_7_l" type="revolute">
    <origin xyz="-0.03 0.17283 0" rpy="-1.57079632679 0 0"/>
    <parent link="yumi_link_2_l"/>
    <child link="yumi_link_3_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.94088" upper="2.94088" effort="300" velocity="3.1416"/>
  </joint>
  <link name="yumi_link_4_l"/>
  <joint name="yumi_joint_3_l" type="revolute">
    <origin xyz="-0.04188 0 0.07873" rpy="1.57079632679 -1.57079632679 0"/>
    <parent link="yumi_link_3_l"/>
    <child link="yumi_link_4_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.155482" upper="1.396263" effort="300" velocity="3.1416"/>
  </joint>
  <link name="yumi_link_5_l"/>
  <joint name="yumi_joint_4_l" type="revolute">
    <origin xyz="0.0405 0.16461 0" rpy="-1.57079632679 0 0"/>
    <parent link="yumi_link_4_l"/>
    <child link="yumi_link_5_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-5.061455" upper="5.061455" effort="300" velocity="6.9813"/>
  </joint>
  <link name="yumi_link_6_l"/>
  <joint name="yumi_joint_5_l" type="revolute">
    <origin xyz="-0.027 0 0.10039" rpy="1.57079632679 0 0"/>
    <parent link="yumi_link_5_l"/>
    <child link="yumi_link_6_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="2.408554" effort="300" velocity="6.9813"/>
  </joint>
  <link name="yumi_link_7_l"/>
  <joint name="yumi_joint_6_l" type="revolute">
    <origin xyz="0.027 0.029 0" rpy="-1.57079632679 0 0"/>
    <parent link="yumi_link_6_l"/>
    <child link="yumi_link_7_l"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.996804" upper="3.996804" effort="300" velocity="6.9813"/>
  </joint>
  <link name="gripper_l_base"/>
  <joint name="gripper_l_base_joint" type="fixed">
    <origin xyz="0 0 0.007" rpy="0 0 3.141592653589793"/>
    <parent link="yumi_link_7_l"/>
    <child link="gripper_l_base"/>
  </joint>
  <link name="gripper_l_finger_r"/>
  <joint name="gripper_l_joint" type="prismatic">
    <origin xyz="0 -0.0065 0.0837" rpy="0 0 0"/>
    <parent link="gripper_l_base"/>
    <child link="gripper_l_finger_r"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.025" effort="20" velocity="2"/>
  </joint>
  <link name="gripper_l_finger_l"/>
  <joint name="gripper_l_joint_m" type="prismatic">
    <origin xyz="0 0.0065 0.0837" rpy="0 0 3.141592653589793"/>
    <parent link="gripper_l_base"/>
    <child link="gripper_l_finger_l"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.025" effort="20" velocity="2"/>
    <mimic joint="gripper_l_joint"/>
  </joint>
  <link name="yumi_tcp_l"/>
  <joint name="yumi_tcp_l_joint" type="fixed">
    <origin xyz="0 0 0.1212" rpy="0 0 0"/>
    <parent link="yumi_link_7_l"/>
    <child link="yumi_tcp_l"/>
  </joint>
</robot>
