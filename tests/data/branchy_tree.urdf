<?xml version="1.0"?>
<!-- A test tree for the dynamics, written for the tests: prismatic joints inside chains, a root with
     one child, a body with four children, a two-child branch point deep in an arm, a chain longer
     than the others, general axes, rotated inertias and a fixed link to merge. No collision geometry. -->
<robot name="branchy_tree">
  <link name="base"><inertial><origin xyz="0.01 -0.015 0.03" rpy="0.1 -0.2 0.3"/><mass value="3.0"/><inertia ixx="0.021" iyy="0.03" izz="0.025500000000000002" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="spine"><inertial><origin xyz="0.02 -0.01 0.03" rpy="0.1 -0.2 0.3"/><mass value="1.5"/><inertia ixx="0.022" iyy="0.03" izz="0.026000000000000002" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="chest"><inertial><origin xyz="0.03 -0.005000000000000001 0.03" rpy="0.1 -0.2 0.3"/><mass value="2.0"/><inertia ixx="0.023" iyy="0.03" izz="0.026500000000000003" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="head"><inertial><origin xyz="0.04 0.0 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.8"/><inertia ixx="0.024" iyy="0.03" izz="0.027000000000000003" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="arm_l1"><inertial><origin xyz="0.05 0.005000000000000001 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.6"/><inertia ixx="0.025" iyy="0.03" izz="0.0275" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="arm_l2"><inertial><origin xyz="0.06 -0.02 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.5"/><inertia ixx="0.026000000000000002" iyy="0.03" izz="0.028" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="hand_l"><inertial><origin xyz="0.0 -0.014999999999999996 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.3"/><inertia ixx="0.027" iyy="0.03" izz="0.0285" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="arm_r1"><inertial><origin xyz="0.009999999999999995 -0.009999999999999998 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.6"/><inertia ixx="0.028" iyy="0.03" izz="0.029" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="arm_r2"><inertial><origin xyz="0.01999999999999999 -0.005000000000000001 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.5"/><inertia ixx="0.029" iyy="0.03" izz="0.029500000000000002" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="finger_a"><inertial><origin xyz="0.03 3.469446951953614e-18 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.1"/><inertia ixx="0.03" iyy="0.03" izz="0.030000000000000002" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="finger_b"><inertial><origin xyz="0.039999999999999994 0.005000000000000001 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.1"/><inertia ixx="0.031" iyy="0.03" izz="0.0305" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="sensor"><inertial><origin xyz="0.04999999999999999 -0.02 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.05"/><inertia ixx="0.032" iyy="0.03" izz="0.031" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="tail1"><inertial><origin xyz="0.06 -0.014999999999999996 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.2"/><inertia ixx="0.033" iyy="0.03" izz="0.0315" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="tail2"><inertial><origin xyz="0.0 -0.009999999999999992 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.2"/><inertia ixx="0.034" iyy="0.03" izz="0.032" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="tail3"><inertial><origin xyz="0.009999999999999981 -0.005000000000000001 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.2"/><inertia ixx="0.035" iyy="0.03" izz="0.0325" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="tail4"><inertial><origin xyz="0.01999999999999999 3.469446951953614e-18 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.2"/><inertia ixx="0.036000000000000004" iyy="0.03" izz="0.033" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="tail5"><inertial><origin xyz="0.03 0.005000000000000008 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.2"/><inertia ixx="0.037000000000000005" iyy="0.03" izz="0.0335" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="tail6"><inertial><origin xyz="0.03999999999999998 -0.02 0.03" rpy="0.1 -0.2 0.3"/><mass value="0.2"/><inertia ixx="0.038000000000000006" iyy="0.03" izz="0.034" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <joint name="j_spine" type="revolute"><parent link="base"/><child link="spine"/><origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_lift" type="prismatic"><parent link="spine"/><child link="chest"/><origin xyz="0.01 0 0.3" rpy="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_neck" type="continuous"><parent link="chest"/><child link="head"/><origin xyz="0 0 0.25" rpy="0 0 0.4"/><axis xyz="0 0 1"/></joint>
  <joint name="j_arm_l1" type="revolute"><parent link="chest"/><child link="arm_l1"/><origin xyz="0 0.2 0.1" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_arm_l2" type="prismatic"><parent link="arm_l1"/><child link="arm_l2"/><origin xyz="0 0.15 0" rpy="0 0.2 0"/><axis xyz="0.6 0 0.8"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_arm_l3" type="revolute"><parent link="arm_l2"/><child link="hand_l"/><origin xyz="0 0.1 0" rpy="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_arm_r1" type="revolute"><parent link="chest"/><child link="arm_r1"/><origin xyz="0 -0.2 0.1" rpy="-0.3 0 0"/><axis xyz="0.3 0.4 0.866025"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_arm_r2" type="revolute"><parent link="arm_r1"/><child link="arm_r2"/><origin xyz="0 -0.15 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_finger_a" type="revolute"><parent link="arm_r2"/><child link="finger_a"/><origin xyz="0.02 -0.05 0" rpy="0 0.7 0"/><axis xyz="1 0 0"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_finger_b" type="prismatic"><parent link="arm_r2"/><child link="finger_b"/><origin xyz="-0.02 -0.05 0" rpy="0 0 0"/><axis xyz="0.7071068 0.7071068 0"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_sensor" type="fixed"><parent link="arm_r2"/><child link="sensor"/><origin xyz="0 -0.03 0.02" rpy="0 0 1"/></joint>
  <joint name="j_tail1" type="revolute"><parent link="chest"/><child link="tail1"/><origin xyz="-0.1 0 -0.05" rpy="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_tail2" type="revolute"><parent link="tail1"/><child link="tail2"/><origin xyz="-0.08 0 0" rpy="0 0.2 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_tail3" type="revolute"><parent link="tail2"/><child link="tail3"/><origin xyz="-0.08 0 0" rpy="0 0.30000000000000004 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_tail4" type="revolute"><parent link="tail3"/><child link="tail4"/><origin xyz="-0.08 0 0" rpy="0 0.4 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_tail5" type="revolute"><parent link="tail4"/><child link="tail5"/><origin xyz="-0.08 0 0" rpy="0 0.5 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
  <joint name="j_tail6" type="revolute"><parent link="tail5"/><child link="tail6"/><origin xyz="-0.08 0 0" rpy="0 0.6000000000000001 0"/><axis xyz="0 0 1"/><limit lower="-1.2" upper="1.3" effort="100" velocity="5"/></joint>
</robot>
