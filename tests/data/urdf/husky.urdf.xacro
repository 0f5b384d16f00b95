<?xml version="1.0"?>
<!-- A four-wheel robot in the shape of Clearpath's husky_description
     (github.com/husky/husky, husky_description/urdf/husky.urdf.xacro and wheel.urdf.xacro):
     xacro properties and a wheel macro, base_footprint -> base_link, the body's mass on a
     separate inertial_link, wheels with cylinder collisions turned by rpy, a sensor link
     without inertial. Dimensions and masses are the file's (as cited in
     skidsteer.model.presets "husky"); the wheels' own inertia tensors are left out, as
     the preset takes the wheels as point masses. As in the real file, the body's centre of
     mass lies 0.085 m right of base_link (the import warns; the preset assumes it on the
     centreline). Written for the skidsteer tests; the real files are in real/. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="husky">
  <xacro:property name="wheelbase" value="0.5120"/>
  <xacro:property name="track" value="0.5708"/>
  <xacro:property name="wheel_vertical_offset" value="0.03282"/>
  <xacro:property name="wheel_radius" value="0.1651"/>
  <xacro:property name="wheel_width" value="0.1143"/>

  <link name="base_footprint"/>
  <link name="base_link">
    <visual><geometry><box size="0.99 0.67 0.39"/></geometry></visual>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <origin xyz="0 0 ${wheel_radius - wheel_vertical_offset}" rpy="0 0 0"/>
    <parent link="base_footprint"/><child link="base_link"/>
  </joint>
  <link name="inertial_link">
    <inertial>
      <mass value="46.034"/>
      <origin xyz="-0.00065 -0.085 0.062"/>
      <inertia ixx="0.6022" ixy="-0.02364" ixz="-0.1197" iyy="1.7386" iyz="-0.001544" izz="2.0296"/>
    </inertial>
  </link>
  <joint name="inertial_joint" type="fixed">
    <parent link="base_link"/><child link="inertial_link"/><origin xyz="0 0 0"/>
  </joint>
  <link name="imu_link"/>
  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/><child link="imu_link"/><origin xyz="0.19 0 0.149"/>
  </joint>

  <xacro:macro name="husky_wheel" params="wheel_prefix *joint_pose">
    <link name="${wheel_prefix}_wheel_link">
      <inertial>
        <mass value="2.637"/>
        <origin xyz="0 0 0"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
      </inertial>
      <collision>
        <origin xyz="0 0 0" rpy="${pi/2} 0 0"/>
        <geometry><cylinder length="${wheel_width}" radius="${wheel_radius}"/></geometry>
      </collision>
    </link>
    <joint name="${wheel_prefix}_wheel_joint" type="continuous">
      <parent link="base_link"/><child link="${wheel_prefix}_wheel_link"/>
      <xacro:insert_block name="joint_pose"/>
      <axis xyz="0 1 0" rpy="0 0 0"/>
    </joint>
  </xacro:macro>

  <xacro:husky_wheel wheel_prefix="front_left">
    <origin xyz="${wheelbase/2} ${track/2} ${wheel_vertical_offset}" rpy="0 0 0"/>
  </xacro:husky_wheel>
  <xacro:husky_wheel wheel_prefix="front_right">
    <origin xyz="${wheelbase/2} ${-track/2} ${wheel_vertical_offset}" rpy="0 0 0"/>
  </xacro:husky_wheel>
  <xacro:husky_wheel wheel_prefix="rear_left">
    <origin xyz="${-wheelbase/2} ${track/2} ${wheel_vertical_offset}" rpy="0 0 0"/>
  </xacro:husky_wheel>
  <xacro:husky_wheel wheel_prefix="rear_right">
    <origin xyz="${-wheelbase/2} ${-track/2} ${wheel_vertical_offset}" rpy="0 0 0"/>
  </xacro:husky_wheel>
</robot>
