<?xml version="1.0"?>
<!-- Pepper, kinematics only: written by graspflow from the joint table in shared/pepper-facts.md
     (pepper_description, Apache-2.0; NAOqi 2.5 docs). No meshes: Pepper's meshes are not
     redistributable. Units: metres, radians, rad/s. The bottom ("mouth") camera uses the NAOqi
     position (0.0936, 0, 0.0616) from Head, pitched down 40 degrees. -->
<robot name="pepper">
  <link name="torso"/>
  <link name="Neck"/>
  <link name="Head"/>
  <link name="LShoulder"/>
  <link name="LBicep"/>
  <link name="LElbow"/>
  <link name="LForeArm"/>
  <link name="l_wrist"/>
  <link name="l_gripper"/>
  <link name="RShoulder"/>
  <link name="RBicep"/>
  <link name="RElbow"/>
  <link name="RForeArm"/>
  <link name="r_wrist"/>
  <link name="r_gripper"/>
  <link name="Hip"/>
  <link name="Pelvis"/>
  <link name="Tibia"/>
  <link name="base_footprint"/>
  <link name="CameraBottom_frame"/>
  <link name="CameraBottom_optical_frame"/>
  <joint name="HeadYaw" type="revolute">
    <parent link="torso"/>
    <child link="Neck"/>
    <origin xyz="-0.038 0 0.1699" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.08567" upper="2.08567" velocity="7.33998" effort="1"/>
  </joint>
  <joint name="HeadPitch" type="revolute">
    <parent link="Neck"/>
    <child link="Head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.706858" upper="0.637045" velocity="9.22756" effort="1"/>
  </joint>
  <joint name="LShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="LShoulder"/>
    <origin xyz="-0.057 0.14974 0.08682" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.08567" upper="2.08567" velocity="7.33998" effort="1"/>
  </joint>
  <joint name="LShoulderRoll" type="revolute">
    <parent link="LShoulder"/>
    <child link="LBicep"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.00872665" upper="1.56207" velocity="9.22756" effort="1"/>
  </joint>
  <joint name="LElbowYaw" type="revolute">
    <parent link="LBicep"/>
    <child link="LElbow"/>
    <origin xyz="0.1812 0.015 0.00013" rpy="0 -0.157079 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.08567" upper="2.08567" velocity="7.33998" effort="1"/>
  </joint>
  <joint name="LElbowRoll" type="revolute">
    <parent link="LElbow"/>
    <child link="LForeArm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.56207" upper="-0.00872665" velocity="9.22756" effort="1"/>
  </joint>
  <joint name="LWristYaw" type="revolute">
    <parent link="LForeArm"/>
    <child link="l_wrist"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.82387" upper="1.82387" velocity="17.3835" effort="1"/>
  </joint>
  <joint name="LHand" type="revolute">
    <parent link="l_wrist"/>
    <child link="l_gripper"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.02" upper="0.98" velocity="12.56" effort="1"/>
  </joint>
  <joint name="RShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="RShoulder"/>
    <origin xyz="-0.057 -0.14974 0.08682" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.08567" upper="2.08567" velocity="7.33998" effort="1"/>
  </joint>
  <joint name="RShoulderRoll" type="revolute">
    <parent link="RShoulder"/>
    <child link="RBicep"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.56207" upper="-0.00872665" velocity="9.22756" effort="1"/>
  </joint>
  <joint name="RElbowYaw" type="revolute">
    <parent link="RBicep"/>
    <child link="RElbow"/>
    <origin xyz="0.1812 -0.015 0.00013" rpy="0 -0.157079 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.08567" upper="2.08567" velocity="7.33998" effort="1"/>
  </joint>
  <joint name="RElbowRoll" type="revolute">
    <parent link="RElbow"/>
    <child link="RForeArm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.00872665" upper="1.56207" velocity="9.22756" effort="1"/>
  </joint>
  <joint name="RWristYaw" type="revolute">
    <parent link="RForeArm"/>
    <child link="r_wrist"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.82387" upper="1.82387" velocity="17.3835" effort="1"/>
  </joint>
  <joint name="RHand" type="revolute">
    <parent link="r_wrist"/>
    <child link="r_gripper"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.02" upper="0.98" velocity="12.56" effort="1"/>
  </joint>
  <joint name="HipRoll" type="revolute">
    <parent link="torso"/>
    <child link="Hip"/>
    <origin xyz="2e-05 0 -0.139" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.514872" upper="0.514872" velocity="2.27032" effort="1"/>
  </joint>
  <joint name="HipPitch" type="revolute">
    <parent link="Hip"/>
    <child link="Pelvis"/>
    <origin xyz="0 0 -0.079" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.03847" upper="1.03847" velocity="2.93276" effort="1"/>
  </joint>
  <joint name="KneePitch" type="revolute">
    <parent link="Pelvis"/>
    <child link="Tibia"/>
    <origin xyz="0 0 -0.268" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.514872" upper="0.514872" velocity="2.93276" effort="1"/>
  </joint>
  <joint name="Tibia_base_footprint_fixed" type="fixed">
    <parent link="Tibia"/>
    <child link="base_footprint"/>
    <origin xyz="0 0 -0.334" rpy="0 0 0"/>
  </joint>
  <joint name="CameraBottom_sensor_fixed" type="fixed">
    <parent link="Head"/>
    <child link="CameraBottom_frame"/>
    <origin xyz="0.0936 0 0.0616" rpy="0 0.698132 0"/>
  </joint>
  <joint name="CameraBottom_optical_frame_fixed" type="fixed">
    <parent link="CameraBottom_frame"/>
    <child link="CameraBottom_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963 0 -1.5707963"/>
  </joint>
</robot>
