<?xml version="1.0"?>
<package format="3">
  <name>jk_catkin_consumer</name>
  <version>0.1.0</version>
  <description>
    A downstream catkin package of the install-space test
    (test/downstream/run.sh): links joint_kinetics through
    find_package(catkin REQUIRED COMPONENTS joint_kinetics).
  </description>
  <maintainer email="dev@joint-kinetics.invalid">joint_kinetics developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>joint_kinetics</depend>
</package>
