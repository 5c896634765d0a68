<?xml version="1.0"?>
<!-- A WSG-50-like parallel-jaw gripper (110 mm stroke) with two GelSlim-like pads.
     Conventions (see assets/gripper/README.md): the root link is the hand (tool) frame, origin midway
     between the two pad surfaces at the pads' centre height, x = closing axis (left finger at -x),
     y = lateral, z up towards the wrist. Each finger hangs on a prismatic joint whose axis is that
     finger's closing direction, lower limit = open, upper limit = closed. Each pad is a link fixed to
     its finger whose frame is the pad frame: origin at the centre of the undeformed gel surface, z along
     the gel's outward normal, x along the image columns u (rows v run along -y of this frame). -->
<robot name="wsg50_gelslim">
  <link name="hand">
    <inertial>
      <origin xyz="0 0 0.09"/>
      <mass value="1.2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0025"/>
    </inertial>
    <collision name="palm">
      <origin xyz="0 0 0.09"/>
      <geometry><box size="0.146 0.05 0.06"/></geometry>
    </collision>
  </link>

  <link name="left_finger">
    <inertial>
      <origin xyz="-0.011 0 0.021"/>
      <mass value="0.08"/>
      <inertia ixx="0.00006" ixy="0" ixz="0" iyy="0.00006" iyz="0" izz="0.00001"/>
    </inertial>
    <collision name="left_finger_body">
      <origin xyz="-0.011 0 0.021"/>
      <geometry><box size="0.01 0.024 0.078"/></geometry>
    </collision>
  </link>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="hand"/>
    <child link="left_finger"/>
    <origin xyz="-0.055 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.055" effort="80" velocity="0.42"/>
  </joint>
  <link name="left_pad">
    <inertial>
      <origin xyz="0 0 -0.003"/>
      <mass value="0.02"/>
      <inertia ixx="0.000002" ixy="0" ixz="0" iyy="0.000002" iyz="0" izz="0.000004"/>
    </inertial>
    <collision name="left_gel">
      <origin xyz="0 0 -0.003"/>
      <geometry><box size="0.032 0.024 0.006"/></geometry>
    </collision>
  </link>
  <joint name="left_pad_joint" type="fixed">
    <parent link="left_finger"/>
    <child link="left_pad"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>

  <link name="right_finger">
    <inertial>
      <origin xyz="0.011 0 0.021"/>
      <mass value="0.08"/>
      <inertia ixx="0.00006" ixy="0" ixz="0" iyy="0.00006" iyz="0" izz="0.00001"/>
    </inertial>
    <collision name="right_finger_body">
      <origin xyz="0.011 0 0.021"/>
      <geometry><box size="0.01 0.024 0.078"/></geometry>
    </collision>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="hand"/>
    <child link="right_finger"/>
    <origin xyz="0.055 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.055" effort="80" velocity="0.42"/>
  </joint>
  <link name="right_pad">
    <inertial>
      <origin xyz="0 0 -0.003"/>
      <mass value="0.02"/>
      <inertia ixx="0.000002" ixy="0" ixz="0" iyy="0.000002" iyz="0" izz="0.000004"/>
    </inertial>
    <collision name="right_gel">
      <origin xyz="0 0 -0.003"/>
      <geometry><box size="0.032 0.024 0.006"/></geometry>
    </collision>
  </link>
  <joint name="right_pad_joint" type="fixed">
    <parent link="right_finger"/>
    <child link="right_pad"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
</robot>
