<?xml version="1.0"?>
<!-- A mallet of our own (issue 22's proposal test): a 200 mm handle of 24 mm diameter and a heavy
     round head (100 mm diameter, 140 mm long) across its end. Seen from above the head covers
     more area than the handle, so the cloud's centroid lies on the head, where no band fits the
     stroke; the handle beside it is an easy grasp. Centre of mass in the head. -->
<robot name="mallet">
  <link name="mallet">
    <inertial>
      <origin xyz="0.095 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="4.0e-04" ixy="0" ixz="0" iyy="9.0e-04" iyz="0" izz="9.0e-04"/>
    </inertial>
    <collision name="handle">
      <origin xyz="-0.04 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.012" length="0.20"/></geometry>
    </collision>
    <collision name="head">
      <origin xyz="0.11 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.05" length="0.14"/></geometry>
    </collision>
  </link>
</robot>
