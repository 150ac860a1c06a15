<?xml version="1.0"?>
<!--
  Pepper (SoftBank Robotics) made of primitive shapes, for the ball-throwing task of
  Hou et al., "Shaping Imbalance into Balance" (paper section IV-B).

  Sources of the facts (no meshes or other files are copied):
  - Joint origins, axes and limits of the leg chain (KneePitch, HipPitch, HipRoll) and of the
    right arm (RShoulderPitch, RShoulderRoll, RElbowYaw, RElbowRoll, RWristYaw, RHand), and the
    link masses: the Apache-2.0 pepper_description URDF (ros-naoqi/pepper_robot, generated from
    Aldebaran's kinematic data; same numbers in jrl-umi3218/pepper_description urdf/pepper.urdf).
  - RHand is the hand opening 0..1 as in NAOqi's joint list (Aldebaran documentation,
    "Pepper - Joints"); the URDF's r_gripper frame is NAOqi's RHand point.
  - Overall size (1.21 m tall, 0.48 m wide, 0.425 m deep) and the base footprint: Aldebaran's
    "Pepper - Dimensions" page and the bumper positions of pepper_description (front at
    x = 0.129 m, back at x = -0.251 m).
  Shapes are boxes, cylinders and spheres sized to these dimensions; inertias are rough box
  approximations (only the kinematics matter for the throw).

  Root: a fixed "world" link; the prismatic joint base_x moves the robot along the world x
  axis. base_link is NAOqi's FRAME_ROBOT: on the floor under the robot, x forward, z up.
-->
<robot name="pepper_primitive">
  <material name="white"><color rgba="0.93 0.93 0.93 1"/></material>
  <material name="grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>

  <link name="world"/>

  <joint name="base_x" type="prismatic">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="0.55"/>
  </joint>

  <!-- Mobile base: footprint 0.425 m (x) by 0.48 m (y), body up to the knee at 0.334 m. -->
  <link name="base_link">
    <inertial>
      <origin xyz="-0.047 0 0.15"/>
      <mass value="11.6"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.35"/>
    </inertial>
    <visual>
      <origin xyz="-0.047 0 0.15"/>
      <geometry><box size="0.425 0.48 0.30"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="-0.047 0 0.15"/>
      <geometry><box size="0.425 0.48 0.30"/></geometry>
    </collision>
  </link>

  <joint name="base_joint" type="fixed">
    <parent link="base_link"/>
    <child link="Tibia"/>
    <origin xyz="0 0 0.334" rpy="0 0 0"/>
  </joint>
  <link name="Tibia">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.017"/>
      <geometry><cylinder radius="0.13" length="0.034"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <joint name="KneePitch" type="revolute">
    <parent link="Tibia"/>
    <child link="Pelvis"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.514872" upper="0.514872" effort="27.702" velocity="2.93276"/>
  </joint>
  <link name="Pelvis">
    <inertial>
      <origin xyz="0 0 0.134"/>
      <mass value="2.45917"/>
      <inertia ixx="0.034" ixy="0" ixz="0" iyy="0.030" iyz="0" izz="0.014"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.134"/>
      <geometry><cylinder radius="0.09" length="0.268"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.134"/>
      <geometry><cylinder radius="0.09" length="0.268"/></geometry>
    </collision>
  </link>

  <joint name="HipPitch" type="revolute">
    <parent link="Pelvis"/>
    <child link="Hip"/>
    <origin xyz="0 0 0.268" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.03847" upper="1.03847" effort="19.787" velocity="2.93276"/>
  </joint>
  <link name="Hip">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="1.02338"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.0064" iyz="0" izz="0.0044"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04"/>
      <geometry><cylinder radius="0.08" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <joint name="HipRoll" type="revolute">
    <parent link="Hip"/>
    <child link="HipOffset"/>
    <origin xyz="-0.00002 0 0.079" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.514872" upper="0.514872" effort="10.1884" velocity="2.27032"/>
  </joint>
  <link name="HipOffset">
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>

  <joint name="hip_fixed" type="fixed">
    <parent link="HipOffset"/>
    <child link="torso"/>
    <origin xyz="0 0 0.139" rpy="0 0 0"/>
  </joint>
  <!-- Torso (chest with the tablet) and head; the neck is 0.1699 m above the torso origin. -->
  <link name="torso">
    <inertial>
      <origin xyz="0.00322 0 -0.01029"/>
      <mass value="3.99533"/>
      <inertia ixx="0.0453" ixy="0" ixz="0" iyy="0.0433" iyz="0" izz="0.0259"/>
    </inertial>
    <visual>
      <origin xyz="-0.01 0 -0.02"/>
      <geometry><box size="0.22 0.26 0.30"/></geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0.0839249 0 0.06251" rpy="0 -0.523599 0"/>
      <geometry><box size="0.01 0.246 0.175"/></geometry>
      <material name="black"/>
    </visual>
    <visual>
      <origin xyz="-0.038 0 0.2799"/>
      <geometry><sphere radius="0.11"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="-0.01 0 -0.02"/>
      <geometry><box size="0.22 0.26 0.30"/></geometry>
    </collision>
  </link>

  <!-- Left arm, not used by the task: a fixed cylinder hanging from the left shoulder. -->
  <joint name="left_arm_fixed" type="fixed">
    <parent link="torso"/>
    <child link="LArm"/>
    <origin xyz="-0.057 0.16474 0.08682" rpy="0 0 0"/>
  </joint>
  <link name="LArm">
    <inertial>
      <origin xyz="0 0 -0.17"/>
      <mass value="1.2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.17"/>
      <geometry><cylinder radius="0.035" length="0.34"/></geometry>
      <material name="white"/>
    </visual>
  </link>

  <joint name="RShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="RShoulder"/>
    <origin xyz="-0.057 -0.14974 0.08682" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.08567" upper="2.08567" effort="5.428" velocity="7.33998"/>
  </joint>
  <link name="RShoulder">
    <inertial>
      <mass value="0.3125"/>
      <inertia ixx="0.00036" ixy="0" ixz="0" iyy="0.00014" iyz="0" izz="0.0004"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="white"/>
    </visual>
  </link>

  <joint name="RShoulderRoll" type="revolute">
    <parent link="RShoulder"/>
    <child link="RBicep"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.56207" upper="-0.00872665" effort="2.666" velocity="9.22756"/>
  </joint>
  <link name="RBicep">
    <inertial>
      <origin xyz="0.08151 -0.01284 -0.01017"/>
      <mass value="0.50527"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.00126" iyz="0" izz="0.00116"/>
    </inertial>
    <visual>
      <origin xyz="0.0906 -0.0075 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.035" length="0.1812"/></geometry>
      <material name="white"/>
    </visual>
  </link>

  <joint name="RElbowYaw" type="revolute">
    <parent link="RBicep"/>
    <child link="RElbow"/>
    <origin xyz="0.1812 -0.015 0.00013" rpy="0 -0.157079 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.08567" upper="2.08567" effort="5.428" velocity="7.33998"/>
  </joint>
  <link name="RElbow">
    <inertial>
      <origin xyz="-0.02297 0.00019 0.00119"/>
      <mass value="0.27495"/>
      <inertia ixx="0.00012" ixy="0" ixz="0" iyy="0.00033" iyz="0" izz="0.0003"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="grey"/>
    </visual>
  </link>

  <joint name="RElbowRoll" type="revolute">
    <parent link="RElbow"/>
    <child link="RForeArm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.00872665" upper="1.56207" effort="2.666" velocity="9.22756"/>
  </joint>
  <link name="RForeArm">
    <inertial>
      <origin xyz="0.0593 -0.00271 -0.01014"/>
      <mass value="0.16579"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.0017" iyz="0" izz="0.00027"/>
    </inertial>
    <visual>
      <origin xyz="0.075 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.03" length="0.15"/></geometry>
      <material name="white"/>
    </visual>
  </link>

  <joint name="RWristYaw" type="revolute">
    <parent link="RForeArm"/>
    <child link="r_wrist"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.82387" upper="1.82387" effort="0.2014" velocity="17.3835"/>
  </joint>
  <link name="r_wrist">
    <inertial>
      <origin xyz="0.03536 0.00072 -0.00207"/>
      <mass value="0.27555"/>
      <inertia ixx="0.00015" ixy="0" ixz="0" iyy="0.00043" iyz="0" izz="0.00046"/>
    </inertial>
    <visual>
      <origin xyz="0.0125 0 0"/>
      <geometry><box size="0.025 0.05 0.06"/></geometry>
      <material name="white"/>
    </visual>
  </link>

  <joint name="RHand" type="revolute">
    <parent link="r_wrist"/>
    <child link="r_gripper"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="0.144" velocity="12.56"/>
  </joint>
  <link name="r_gripper">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="white"/>
    </visual>
  </link>
</robot>
