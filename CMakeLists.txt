cmake_minimum_required(VERSION 3.10)
project(joint_kinetics C CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# JK_VERSION (package.xml), JK_SOVERSION (the libraries' ABI version)
include(cmake/jk_version.cmake)
# jk_core, jk_estimator and jk_adapter: shared (installed, linked by other packages) or
# static (-DJK_SHARED=OFF)
option(JK_SHARED "Build jk_core, jk_estimator and jk_adapter as shared libraries" ON)
# installed executables find libjk_*.so beside them without setup.sh
# (lib/joint_kinetics/ -> lib/); the devel space keeps CMake's build rpath
set(CMAKE_INSTALL_RPATH "$ORIGIN/..;$ORIGIN")

option(JK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(JK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Debian's KDL is built without ASan; Eigen must not switch allocators in
  # our objects, or KDL frees memory it did not allocate
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# libFuzzer harnesses (clang): fuzz_<surface>, test/fuzz; sets the
# instrumentation for the whole build dir, so it comes before every target
option(JK_FUZZ "Build the libFuzzer harnesses test/fuzz (CC=clang-14 CXX=clang++-14)" OFF)
if(JK_FUZZ)
  include(test/fuzz/fuzz.cmake)
endif()

# the message packages add headers only, so the adapter and the tools still
# link just urdf and kdl_parser; the node finds roscpp & co. in src/node/node.cmake
find_package(catkin REQUIRED COMPONENTS urdf kdl_parser
  message_generation std_msgs sensor_msgs geometry_msgs)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)

add_message_files(FILES InducedAccelerations.msg JointKinetics.msg JointPowers.msg)
generate_messages(DEPENDENCIES std_msgs sensor_msgs geometry_msgs)

# The libraries other packages link, exported three ways (docs/core.md,
# "Linking the core from your own code"): catkin's joint_kineticsConfig.cmake
# (variables, and the imported targets joint_kinetics::<lib> through the
# CFG_EXTRAS), pkg-config joint_kinetics (catkin's .pc) and jk_core (the C
# core alone). A new public library goes into this list, and is then built,
# installed and exported with the others. jk_estimator (include/jk/estimator.h,
# the node's pipeline for a control loop) is its own library on jk_core
# (src/core/CMakeLists.txt says why).
# jk_assist (include/jk/assist.h) is the example assist controller on jk_core.
set(JK_EXPORTED_LIBRARIES jk_core jk_estimator jk_assist jk_adapter)
# DEPENDS urdfdom: the adapter's public header includes urdf_model/model.h
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${JK_EXPORTED_LIBRARIES}
  CATKIN_DEPENDS message_runtime std_msgs sensor_msgs geometry_msgs
  DEPENDS urdfdom
  CFG_EXTRAS joint_kinetics-targets.cmake
)

# 1. C core (no ROS)
add_subdirectory(src/core)

# 2. adapter: urdfdom -> jk_model (C++, no ROS topics)
# Links urdfdom (its model types are in the public header) and, privately,
# tinyxml2; not catkin_LIBRARIES (urdf, kdl_parser, ...), which the adapter
# does not use: the targets that do link them themselves.
add_library(jk_adapter ${JK_LIBRARY_TYPE} src/adapter/urdf_model.cpp)
target_include_directories(jk_adapter PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(jk_adapter SYSTEM PUBLIC ${urdfdom_INCLUDE_DIRS})
target_link_libraries(jk_adapter PUBLIC jk_core ${urdfdom_LIBRARIES} PRIVATE tinyxml2)
target_compile_options(jk_adapter PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(jk_adapter PROPERTIES VERSION ${JK_VERSION} SOVERSION ${JK_SOVERSION})

# the warnings of every test program, of the node and of the simulator
# (src/node/node.cmake, src/sim/sim.cmake); errors with JK_WERROR
set(JK_WARNINGS -Wall -Wextra -Wpedantic)
if(JK_WERROR)
  list(APPEND JK_WARNINGS -Werror)
endif()

# 3. node
include(src/node/node.cmake)
include(src/sim/sim.cmake)
include(src/assist/assist.cmake)

# 4. tools
# jk_analyze --bag / --out-bag / --params: rosbag's C++ API, tf2's buffer
# (a bag's /tf), yaml-cpp (the node's parameter file); found by package as
# in src/node/node.cmake, so that the adapter stays free of them
find_package(rosbag REQUIRED)
find_package(tf2 REQUIRED)
find_package(tf2_msgs REQUIRED)
find_package(yaml-cpp REQUIRED)
add_library(jk_analyze_bag STATIC src/tools/bag_input.cpp src/tools/bag_check.cpp
  src/tools/bag_output.cpp src/tools/bag_writer.cpp src/tools/node_params.cpp
  src/tools/moving_base.cpp)
target_include_directories(jk_analyze_bag PUBLIC src/tools)
target_include_directories(jk_analyze_bag SYSTEM PUBLIC
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION} ${catkin_INCLUDE_DIRS}
  ${rosbag_INCLUDE_DIRS} ${tf2_INCLUDE_DIRS} ${tf2_msgs_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR})
# bz2 and roslz4 (rosbag's own dependencies): bag_check.cpp decompresses
# chunks to check them before rosbag parses them
target_link_libraries(jk_analyze_bag PUBLIC jk_adapter ${rosbag_LIBRARIES} ${tf2_LIBRARIES}
  ${YAML_CPP_LIBRARIES} roslz4 bz2)
target_compile_options(jk_analyze_bag PRIVATE -Wall -Wextra -Wpedantic)
add_dependencies(jk_analyze_bag ${PROJECT_NAME}_generate_messages_cpp)

add_executable(jk_analyze src/tools/jk_analyze.cpp src/tools/csv.cpp src/tools/huge_pages.cpp)
target_link_libraries(jk_analyze jk_analyze_bag pthread)
target_compile_options(jk_analyze PRIVATE -Wall -Wextra -Wpedantic)

# jk_analyze's gait reports, conventions and .sto (src/tools/gait.h), a
# library for jk_analyze and fuzz_csv: yaml-cpp reads --conventions files;
# plot_gait.py is looked up beside the executable (install space), then in
# scripts/ (devel space)
find_package(yaml-cpp REQUIRED)
add_library(jk_analyze_gait STATIC src/tools/gait.cpp src/tools/conventions.cpp
  src/tools/sto.cpp src/tools/atomic_write.cpp)
target_include_directories(jk_analyze_gait PUBLIC src/tools)
target_include_directories(jk_analyze_gait SYSTEM PRIVATE ${YAML_CPP_INCLUDE_DIR})
target_link_libraries(jk_analyze_gait PUBLIC jk_adapter PRIVATE ${YAML_CPP_LIBRARIES})
target_compile_options(jk_analyze_gait PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(jk_analyze_gait PRIVATE JK_SCRIPTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scripts")
target_link_libraries(jk_analyze jk_analyze_gait)

add_executable(jk_bench src/tools/jk_bench.cpp src/tools/kdl_model.cpp)
target_include_directories(jk_bench PRIVATE src/tools ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(jk_bench jk_adapter ${orocos_kdl_LIBRARIES} ${catkin_LIBRARIES} tinyxml2)
target_compile_options(jk_bench PRIVATE -Wall -Wextra)
target_compile_definitions(jk_bench PRIVATE JK_URDF_DIR="${CMAKE_CURRENT_SOURCE_DIR}/urdf")
# MuJoCo (Debian libmujoco-dev) for the mj_* lines, optional. Not through
# find_package(mujoco): Debian's mujoco::mujoco lists /usr/include/libqhull_r/,
# which no package installs, and CMake rejects the target.
find_path(JK_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(JK_MUJOCO_LIBRARY mujoco)
if(JK_MUJOCO_INCLUDE_DIR AND JK_MUJOCO_LIBRARY)
  target_include_directories(jk_bench PRIVATE ${JK_MUJOCO_INCLUDE_DIR})
  target_link_libraries(jk_bench ${JK_MUJOCO_LIBRARY})
  target_compile_definitions(jk_bench PRIVATE JK_HAVE_MUJOCO=1)
else()
  message(WARNING "MuJoCo (libmujoco-dev, scripts/deps.sh) not found: jk_bench without mj_* lines")
endif()

# tests: plain GoogleTest under ctest (catkin's run_tests exits 0 on failure)
if(CATKIN_ENABLE_TESTING OR BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  # A test program test/<name>.cpp (the core's: one per source of src/core/,
  # test_<source>.cpp), linked with the libraries named after the name
  # (jk_kdl_compare for KDL as an oracle).
  function(jk_test name)
    add_executable(${name} test/${name}.cpp)
    target_link_libraries(${name} jk_adapter ${ARGN} GTest::gtest GTest::gtest_main pthread)
    target_include_directories(${name} PRIVATE test)
    target_include_directories(${name} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
    target_compile_definitions(${name} PRIVATE JK_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    target_compile_options(${name} PRIVATE ${JK_WARNINGS})
    add_test(NAME ${name} COMMAND ${name} --gtest_output=xml:${CMAKE_BINARY_DIR}/test_results/${name}.xml)
  endfunction()

  # Orocos KDL as an oracle (test/kdl_compare.h) for test_rnea, test_crba,
  # test_aba and test_kinematics
  add_library(jk_kdl_compare STATIC test/kdl_compare.cpp src/tools/kdl_model.cpp)
  target_include_directories(jk_kdl_compare PUBLIC test src/tools)
  target_include_directories(jk_kdl_compare SYSTEM PUBLIC ${orocos_kdl_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})
  # kdl_parser and urdf are in catkin_LIBRARIES, which the adapter no longer links
  target_link_libraries(jk_kdl_compare PUBLIC jk_adapter GTest::gtest ${orocos_kdl_LIBRARIES} ${catkin_LIBRARIES})
  target_compile_options(jk_kdl_compare PRIVATE ${JK_WARNINGS})

  jk_test(test_builder)
  jk_test(test_model)
  jk_test(test_data)
  jk_test(test_kinematics jk_kdl_compare)
  target_include_directories(test_kinematics PRIVATE src/core)  # core.h: jk_sincos
  jk_test(test_rnea jk_kdl_compare)
  jk_test(test_crba jk_kdl_compare)
  jk_test(test_aba jk_kdl_compare)
  jk_test(test_coriolis)
  jk_test(test_induced)
  jk_test(test_energy)
  jk_test(test_integrate)
  jk_test(test_filter)
  jk_test(test_mimic)
  jk_test(test_rotation)
  # the no-allocation proof of every compute function: one program, since it
  # replaces malloc for the whole program
  jk_test(test_alloc jk_estimator jk_assist)
  jk_test(test_urdf_model)
  # csv::write's "%.17g" (src/tools/format17.h) against snprintf
  jk_test(test_csv_format)
  target_include_directories(test_csv_format PRIVATE src/tools)
  jk_test(test_estimator jk_estimator)
  jk_test(test_assist jk_assist)
  # the estimator from plain C: C11, jk_estimator and jk_core only
  add_executable(test_estimator_c test/test_estimator_c.c)
  set_target_properties(test_estimator_c PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_link_libraries(test_estimator_c jk_estimator)
  target_compile_options(test_estimator_c PRIVATE ${JK_WARNINGS})
  add_test(NAME test_estimator_c COMMAND test_estimator_c)
  add_test(NAME test_jk_analyze
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/test_jk_analyze.py
            $<TARGET_FILE:jk_analyze> ${CMAKE_CURRENT_SOURCE_DIR}
            --junit ${CMAKE_BINARY_DIR}/test_results/test_jk_analyze.xml)
  # --bag, --out-bag, --params (bags written with python3-rosbag)
  add_test(NAME test_jk_analyze_bag
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/test_jk_analyze_bag.py
            $<TARGET_FILE:jk_analyze> ${CMAKE_CURRENT_SOURCE_DIR}
            --junit ${CMAKE_BINARY_DIR}/test_results/test_jk_analyze_bag.xml)
  # moving bases: floating and planar root joints (src/tools/moving_base.h)
  add_test(NAME test_jk_analyze_base
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/test_jk_analyze_base.py
            $<TARGET_FILE:jk_analyze> ${CMAKE_CURRENT_SOURCE_DIR}
            --junit ${CMAKE_BINARY_DIR}/test_results/test_jk_analyze_base.xml)
  include(test/rostest/rostest.cmake)
  # gait reports, conventions, .sto, plot_gait.py and pool_cycles.py
  add_test(NAME test_gait
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/test_gait.py
            $<TARGET_FILE:jk_analyze> ${CMAKE_CURRENT_SOURCE_DIR}
            --junit ${CMAKE_BINARY_DIR}/test_results/test_gait.xml)
endif()

# install space (the message definitions, generated headers and Python
# modules are installed by add_message_files / generate_messages; launch,
# config: src/node/node.cmake; data: src/sim/sim.cmake)
install(TARGETS jk_analyze jk_bench RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# the libraries in lib/ (catkin's place for exported libraries) and their
# imported targets joint_kinetics::jk_core, jk_estimator, jk_adapter,
# loaded by catkin's joint_kineticsConfig.cmake through
# cmake/joint_kinetics-targets.cmake.installspace.in
install(TARGETS ${JK_EXPORTED_LIBRARIES} EXPORT joint_kineticsTargets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
  INCLUDES DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(EXPORT joint_kineticsTargets NAMESPACE joint_kinetics::
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/cmake)
# pkg-config jk_core: the C core alone, jk_estimator: the estimator and the
# core, jk_assist: the assist controller and the core (catkin writes
# joint_kinetics.pc)
configure_file(cmake/jk_core.pc.in ${CMAKE_CURRENT_BINARY_DIR}/jk_core.pc @ONLY)
configure_file(cmake/jk_estimator.pc.in ${CMAKE_CURRENT_BINARY_DIR}/jk_estimator.pc @ONLY)
configure_file(cmake/jk_assist.pc.in ${CMAKE_CURRENT_BINARY_DIR}/jk_assist.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/jk_core.pc ${CMAKE_CURRENT_BINARY_DIR}/jk_estimator.pc
  ${CMAKE_CURRENT_BINARY_DIR}/jk_assist.pc
  DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION}/pkgconfig)
# the Python scripts users run, beside the binaries (rosrun joint_kinetics
# NAME). Not catkin_install_python: its one rewrite, of a '#!/usr/bin/env
# python' line, does not apply to our '#!/usr/bin/python3', and the relay
# it puts into the devel space would give rosrun two plot_kinetics.py there
# (the relay and scripts/ itself), where it now finds one.
install(PROGRAMS scripts/compare_truth.py scripts/plot_kinetics.py scripts/make_example_trial.py
  scripts/plot_gait.py scripts/pool_cycles.py scripts/assist_figures.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
