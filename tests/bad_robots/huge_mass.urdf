<!-- BROKEN: a link of 1e299 kg -->
<!--
  A 3-DOF spatial arm: waist (vertical axis), shoulder and elbow (parallel
  horizontal axes), with a fixed pedestal, a fixed elbow housing, a tool and
  a massless tool-centre-point frame.

  Imported by modelgen.urdf as a serial chain of 3 revolute joints:
  * base_link and pedestal form the fixed base (their inertia is ignored);
  * elbow_housing is merged into upper_arm, tool (and the massless tcp) into
    forearm.
  examples/robots/arm3_urdf_twin.yaml is the same robot written with
  Spong standard DH rows; tests/test_urdf.py checks that both agree.
-->
<robot name="arm3_urdf">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="1e299"/>
      <inertia ixx="0.5" iyy="0.5" izz="0.9" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="base_mount" type="fixed">
    <parent link="base_link"/>
    <child link="pedestal"/>
    <origin xyz="0.1 -0.05 0.02" rpy="0 0 0.3"/>
  </joint>

  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1e299"/>
      <inertia ixx="0.08" iyy="0.08" izz="0.03" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="waist" type="revolute">
    <parent link="pedestal"/>
    <child link="turret"/>
    <origin xyz="0 0 0.2" rpy="0 0 -0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.0" effort="80"/>
  </joint>

  <link name="turret">
    <inertial>
      <origin xyz="0.01 0.02 0.08" rpy="0.1 0.2 0.3"/>
      <mass value="1e299"/>
      <inertia ixx="0.05" iyy="0.045" izz="0.03" ixy="0.002" ixz="-0.001" iyz="0.0015"/>
    </inertial>
  </link>

  <!-- roll = pi/2 turns the joint z axis horizontal; pitch and yaw keep it so -->
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0.05 0.08 0.15" rpy="1.5707963267948966 0.25 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="1.8" velocity="2.0" effort="120"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.2 0.0 0.03" rpy="0 0.15 0.2"/>
      <mass value="1e299"/>
      <inertia ixx="0.012" iyy="0.09" izz="0.088" ixy="0.001" ixz="0.0008" iyz="-0.0005"/>
    </inertial>
  </link>

  <joint name="elbow_housing_mount" type="fixed">
    <parent link="upper_arm"/>
    <child link="elbow_housing"/>
    <origin xyz="0.4 0.02 -0.03" rpy="0 0 0.2"/>
  </joint>

  <link name="elbow_housing">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0.3 0 0"/>
      <mass value="1e299"/>
      <inertia ixx="0.002" iyy="0.002" izz="0.0015" ixy="0.0001" ixz="0" iyz="0.0002"/>
    </inertial>
  </link>

  <!-- roll = pi flips z; the axis 0 0 -1 keeps the elbow parallel to the shoulder -->
  <joint name="elbow" type="revolute">
    <parent link="elbow_housing"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.05" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.5" upper="2.5" velocity="3.0" effort="60"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.15 0.01 0" rpy="0.05 0 -0.1"/>
      <mass value="1e299"/>
      <inertia ixx="0.004" iyy="0.03" izz="0.029" ixy="-0.0006" ixz="0.0003" iyz="0.0002"/>
    </inertial>
  </link>

  <joint name="tool_mount" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0.01" rpy="0.1 -0.2 0.3"/>
  </joint>

  <link name="tool">
    <inertial>
      <origin xyz="0.04 0 0.02" rpy="0 0.5 0"/>
      <mass value="1e299"/>
      <inertia ixx="0.0008" iyy="0.0011" izz="0.0009" ixy="0.00005" ixz="-0.00003" iyz="0.00002"/>
    </inertial>
  </link>

  <joint name="tcp_joint" type="fixed">
    <parent link="tool"/>
    <child link="tcp"/>
    <origin xyz="0.08 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>

  <link name="tcp"/>
</robot>
