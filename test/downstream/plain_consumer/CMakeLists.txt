# A plain CMake project (no catkin, no ROS environment), built by
# test/downstream/run.sh with only -DCMAKE_PREFIX_PATH=<install prefix>:
# find_package(joint_kinetics) loads the installed joint_kineticsConfig.cmake
# and its imported targets joint_kinetics::jk_core, joint_kinetics::jk_estimator,
# joint_kinetics::jk_assist, joint_kinetics::jk_adapter.
cmake_minimum_required(VERSION 3.10)
project(jk_plain_consumer C)

find_package(joint_kinetics 0.1 REQUIRED)
if(JK_EXPECT_PREFIX)
  string(FIND "${joint_kinetics_DIR}" "${JK_EXPECT_PREFIX}/" _at)
  if(NOT _at EQUAL 0)
    message(FATAL_ERROR "joint_kinetics found in ${joint_kinetics_DIR}, not below ${JK_EXPECT_PREFIX}")
  endif()
endif()
get_target_property(_jk_core_location joint_kinetics::jk_core LOCATION)
message(STATUS "joint_kinetics ${joint_kinetics_VERSION}: ${joint_kinetics_DIR}; joint_kinetics::jk_core = ${_jk_core_location}")

add_executable(pendulum main.c)
set_target_properties(pendulum PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(pendulum joint_kinetics::jk_estimator joint_kinetics::jk_assist m)  # and jk_core through them
target_compile_options(pendulum PRIVATE -Wall -Wextra -Wpedantic -Werror)
