# rostest cases for joint_kinetics_node (included from the testing block of
# the top-level CMakeLists.txt). Each case is a .test file in test/rostest/
# and one test program; ctest runs it through run_rostest.py, which runs
# rostest (its own master on a free port), fails when any test fails, and
# leaves the program's JUnit XML in test_results/ beside the gtests' XML.
# catkin's add_rostest is not used: its run_tests target exits 0 when a test
# fails, and its results go to test_results/joint_kinetics/ together with
# rostest's summary XML, where scripts/test_summary.py does not look.
find_package(roscpp REQUIRED)
find_package(tf2_ros REQUIRED)

set(JK_ROSTEST_WARNINGS -Wall -Wextra)
if(JK_WERROR)
  list(APPEND JK_ROSTEST_WARNINGS -Werror)
endif()

add_library(jk_rostest_util STATIC test/rostest/rostest_util.cpp test/rostest/rostest_main.cpp)
target_include_directories(jk_rostest_util PUBLIC test/rostest)
target_include_directories(jk_rostest_util SYSTEM PUBLIC ${roscpp_INCLUDE_DIRS})
target_link_libraries(jk_rostest_util PUBLIC jk_adapter ${roscpp_LIBRARIES} GTest::gtest pthread)
target_compile_options(jk_rostest_util PRIVATE ${JK_ROSTEST_WARNINGS})

# A test program test/rostest/<name>.cpp, built into the devel space, where
# rostest finds it by package and type.
function(jk_rostest_program name)
  add_executable(${name} test/rostest/${name}.cpp ${ARGN})
  target_link_libraries(${name} jk_rostest_util)
  target_compile_options(${name} PRIVATE ${JK_ROSTEST_WARNINGS})
endfunction()

# A case: rostest_<case>.test, run with the devel space's environment.
function(jk_rostest case)
  add_test(NAME rostest_${case}
    COMMAND ${CATKIN_DEVEL_PREFIX}/env.sh /usr/bin/python3
            ${CMAKE_CURRENT_SOURCE_DIR}/test/rostest/run_rostest.py
            ${CMAKE_CURRENT_SOURCE_DIR}/test/rostest/rostest_${case}.test
            ${CMAKE_BINARY_DIR}/test_results)
  # logs and rospack's cache in the build tree; the cases' own time-limit is 45 s
  set_tests_properties(rostest_${case} PROPERTIES TIMEOUT 90
    ENVIRONMENT "ROS_HOME=${CMAKE_BINARY_DIR}/ros_home;PATH=/usr/bin:$ENV{PATH}")
endfunction()

jk_rostest_program(test_static src/tools/kdl_model.cpp)
target_include_directories(test_static PRIVATE src/tools)
target_include_directories(test_static SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS})
target_link_libraries(test_static ${orocos_kdl_LIBRARIES} ${catkin_LIBRARIES} ${tf2_ros_LIBRARIES})
jk_rostest_program(test_stream)
add_dependencies(test_stream ${PROJECT_NAME}_generate_messages_cpp)
target_include_directories(test_stream SYSTEM PRIVATE ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
jk_rostest_program(test_bad_joint_states)
jk_rostest_program(test_bad_wrench)
jk_rostest_program(test_watchdog)
jk_rostest_program(test_no_clock)
jk_rostest_program(test_clock_jump)

jk_rostest(static)
jk_rostest(late_plate_tf)  # the plate's transform after its first wrenches
jk_rostest(stream_velocity)
jk_rostest(stream_position)
jk_rostest(bad_joint_states)
jk_rostest(bad_wrench_zero)
jk_rostest(bad_wrench_skip)
jk_rostest(robot_description)
jk_rostest(watchdog)
jk_rostest(no_clock)
jk_rostest(clock_jump)

# moving base: the pose from tf (tf2_ros broadcaster in the test)
jk_rostest_program(test_moving_base)
target_include_directories(test_moving_base PRIVATE test)
target_include_directories(test_moving_base SYSTEM PRIVATE ${tf2_ros_INCLUDE_DIRS})
target_link_libraries(test_moving_base ${tf2_ros_LIBRARIES})
jk_rostest(moving_base)

# every output topic's content; roslaunch kinetics.launch with each bundled URDF
jk_rostest_program(test_outputs)
add_dependencies(test_outputs ${PROJECT_NAME}_generate_messages_cpp)
target_include_directories(test_outputs SYSTEM PRIVATE ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
jk_rostest(outputs)
# the same case against the nodelet in a manager; not under the sanitizers:
# Debian's manager is not instrumented, and an ASan-built plugin cannot be
# loaded into it ("ASan runtime does not come first")
if(NOT JK_SANITIZE)
  jk_rostest(nodelet)
endif()
jk_rostest(kinetics_launch)

# the human/device split: device efforts from a topic and from joint_states
jk_rostest_program(test_device)
add_dependencies(test_device ${PROJECT_NAME}_generate_messages_cpp)
target_include_directories(test_device SYSTEM PRIVATE ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
jk_rostest(device)

# the live round trip with jk_simulator (src/sim/sim.cmake builds it)
jk_rostest_program(test_round_trip)
target_include_directories(test_round_trip SYSTEM PRIVATE ${tf2_ros_INCLUDE_DIRS})
target_link_libraries(test_round_trip jk_sim ${tf2_ros_LIBRARIES})
add_dependencies(test_round_trip jk_simulator joint_kinetics_node)
jk_rostest(round_trip)
jk_rostest(round_trip_exo)  # the same with an exoskeleton: biological vs the human's true efforts
jk_rostest(round_trip_bag)  # the same through data/leg3_sim.bag and launch/playback.launch
jk_rostest(round_trip_moving_hip)  # the same with the hip moving as a walking pelvis
jk_rostest(round_trip_moving_hip_bag)  # that through data/leg3_sim_moving_hip.bag

# faults a live system meets (publishers and the master restarting): a
# script with its own private master, slower than a rostest case; one JUnit
# XML test case per check in test_results/
add_test(NAME faults_restarts
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/faults/restarts.sh ${CATKIN_DEVEL_PREFIX} ${CMAKE_BINARY_DIR}/test_results)
set_tests_properties(faults_restarts PROPERTIES TIMEOUT 240)

# bag playback faster than real time (issue 10 section 4): every joint
# state answered or its loss flagged, what is answered right; at 1x and 5x
# (at 20x on a loaded machine a run of lost joint states can still restart
# the filters at rest: docs/robustness.md#fast-playback)
add_test(NAME faults_fast_playback
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/faults/fast_playback.sh ${CATKIN_DEVEL_PREFIX} ${CMAKE_BINARY_DIR}/test_results 1 5)
set_tests_properties(faults_fast_playback PROPERTIES TIMEOUT 120)

# robot_description of 1000 joints, as it is and padded to 50 MB, through
# the parameter server to the node (~30 s, peak RSS ~1 GB); under the
# sanitizers the unpadded one only (the 50 MB parse is the slow part, and
# test_rnea's LargeModels already parses 58 MB under them)
if(JK_SANITIZE)
  set(jk_big_sizes 0)
else()
  set(jk_big_sizes 0 50)
endif()
add_test(NAME faults_big_description
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/faults/big_description.sh ${CATKIN_DEVEL_PREFIX}
          ${CMAKE_BINARY_DIR}/test_results ${jk_big_sizes})
set_tests_properties(faults_big_description PROPERTIES TIMEOUT 180)
