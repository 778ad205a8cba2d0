<?xml version="1.0"?>
<!--
  The Franka Emika Panda drawn with primitive shapes, written for primos from the robot's
  published kinematic parameters (joint origins, axes and limits as in franka_description).
  At zero configuration panda_link8 is at (0.088, 0, 0.926) in the frame of panda_link0.
-->
<robot name="panda">
  <material name="white"><color rgba="0.92 0.92 0.92 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.27 1"/></material>

  <link name="panda_link0">
    <visual><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.1"/></geometry><material name="dark"/></visual>
    <visual><origin xyz="0 0 0.2165" rpy="0 0 0"/><geometry><cylinder radius="0.065" length="0.233"/></geometry><material name="white"/></visual>
  </link>
  <link name="panda_link1">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="dark"/></visual>
  </link>
  <link name="panda_link2">
    <visual><origin xyz="0 -0.158 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.06" length="0.316"/></geometry><material name="white"/></visual>
  </link>
  <link name="panda_link3">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.065"/></geometry><material name="dark"/></visual>
    <visual><origin xyz="0.04125 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.055" length="0.0825"/></geometry><material name="white"/></visual>
  </link>
  <link name="panda_link4">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.065"/></geometry><material name="dark"/></visual>
    <visual><origin xyz="-0.04125 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.055" length="0.0825"/></geometry><material name="white"/></visual>
    <visual><origin xyz="-0.0825 0.192 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.055" length="0.384"/></geometry><material name="white"/></visual>
  </link>
  <link name="panda_link5">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry><material name="dark"/></visual>
  </link>
  <link name="panda_link6">
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.06"/></geometry><material name="dark"/></visual>
    <visual><origin xyz="0.044 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.05" length="0.088"/></geometry><material name="white"/></visual>
  </link>
  <link name="panda_link7">
    <visual><origin xyz="0 0 0.0535" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.107"/></geometry><material name="white"/></visual>
  </link>
  <link name="panda_link8"/>
  <link name="panda_hand">
    <visual><origin xyz="0 0 0.033" rpy="0 0 0"/><geometry><box size="0.06 0.2 0.066"/></geometry><material name="white"/></visual>
  </link>
  <link name="panda_hand_tcp"/>
  <link name="panda_leftfinger">
    <visual><origin xyz="0 0.0075 0.025" rpy="0 0 0"/><geometry><box size="0.02 0.015 0.05"/></geometry><material name="dark"/></visual>
  </link>
  <link name="panda_rightfinger">
    <visual><origin xyz="0 -0.0075 0.025" rpy="0 0 0"/><geometry><box size="0.02 0.015 0.05"/></geometry><material name="dark"/></visual>
  </link>

  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 0"/><parent link="panda_link0"/><child link="panda_link1"/>
    <axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><parent link="panda_link1"/><child link="panda_link2"/>
    <axis xyz="0 0 1"/><limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/><parent link="panda_link2"/><child link="panda_link3"/>
    <axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/><parent link="panda_link3"/><child link="panda_link4"/>
    <axis xyz="0 0 1"/><limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/><parent link="panda_link4"/><child link="panda_link5"/>
    <axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><parent link="panda_link5"/><child link="panda_link6"/>
    <axis xyz="0 0 1"/><limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/><parent link="panda_link6"/><child link="panda_link7"/>
    <axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <origin xyz="0 0 0.107" rpy="0 0 0"/><parent link="panda_link7"/><child link="panda_link8"/>
  </joint>
  <joint name="panda_hand_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/><parent link="panda_link8"/><child link="panda_hand"/>
  </joint>
  <joint name="panda_hand_tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/><parent link="panda_hand"/><child link="panda_hand_tcp"/>
  </joint>
  <joint name="panda_finger_joint1" type="prismatic">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/><parent link="panda_hand"/><child link="panda_leftfinger"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="100" velocity="0.2"/>
  </joint>
  <joint name="panda_finger_joint2" type="prismatic">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/><parent link="panda_hand"/><child link="panda_rightfinger"/>
    <axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="100" velocity="0.2"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>
</robot>
