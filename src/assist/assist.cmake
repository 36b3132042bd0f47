# jk_assist (included from the top-level CMakeLists.txt after src/node/node.cmake,
# whose jk_node it builds on): the assist controller of the C core (library
# jk_assist) acting in process on joint_kinetics_node's outputs. The target
# is jk_assist_node (jk_assist is the library's), the program jk_assist.
add_executable(jk_assist_node src/assist/assist_node.cpp)
set_target_properties(jk_assist_node PROPERTIES OUTPUT_NAME jk_assist)
target_link_libraries(jk_assist_node jk_node jk_assist jk_process)
target_compile_options(jk_assist_node PRIVATE ${JK_WARNINGS})
install(TARGETS jk_assist_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING OR BUILD_TESTING)
  # live: launch/assist_demo.launch on a private master (the closed loop's
  # reduction, a stale input, refusals); named like the rostests, which also
  # start a master
  add_test(NAME rostest_assist_demo
    COMMAND ${CATKIN_DEVEL_PREFIX}/env.sh /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/test_assist_demo.py
            ${CATKIN_DEVEL_PREFIX} ${CMAKE_CURRENT_SOURCE_DIR}
            --junit ${CMAKE_BINARY_DIR}/test_results/rostest_assist_demo.xml)
  set_tests_properties(rostest_assist_demo PROPERTIES TIMEOUT 240
    ENVIRONMENT "ROS_HOME=${CMAKE_BINARY_DIR}/ros_home;PATH=/usr/bin:$ENV{PATH};JK_SANITIZED=$<BOOL:${JK_SANITIZE}>")
endif()
