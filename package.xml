<?xml version="1.0"?>
<package format="3">
  <name>joint_kinetics</name>
  <version>0.1.0</version>
  <description>
    Real-time joint kinetics of URDF-described limbs: a C core (RNEA with
    external wrenches and joint reactions, M C G, ABA, induced accelerations,
    joint and segment power, Butterworth filters) with a URDF adapter, the
    offline CSV analyser jk_analyze and the benchmark jk_bench.
  </description>
  <maintainer email="dev@joint-kinetics.invalid">joint_kinetics developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>urdf</depend>
  <depend>liburdfdom-dev</depend>
  <depend>kdl_parser</depend>
  <depend>orocos_kdl</depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-numpy</test_depend>
  <exec_depend>python3-matplotlib</exec_depend>
</package>
