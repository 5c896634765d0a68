<?xml version="1.0"?>
<!-- A hammer of our own (issue 22's proposal test): a 250 mm handle of 24 mm diameter and a
     steel head (100 x 25 x 25 mm) across its end, centre of mass near the head. Seen from above
     the handle dominates, so the band through the cloud's centroid lies on the handle. -->
<robot name="hammer">
  <link name="handle">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="6.0e-06" ixy="0" ixz="0" iyy="4.2e-04" iyz="0" izz="4.2e-04"/>
    </inertial>
    <collision name="handle">
      <origin xyz="0 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.012" length="0.25"/></geometry>
    </collision>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.30"/>
      <inertia ixx="2.6e-04" ixy="0" ixz="0" iyy="3.1e-05" iyz="0" izz="2.6e-04"/>
    </inertial>
    <collision name="head">
      <origin xyz="0 0 0"/>
      <geometry><box size="0.025 0.10 0.025"/></geometry>
    </collision>
  </link>
  <joint name="head_on_handle" type="fixed">
    <parent link="handle"/>
    <child link="head"/>
    <origin xyz="0.1375 0 0"/>
  </joint>
</robot>
