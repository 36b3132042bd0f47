# jk_simulator and its ROS-free simulation library (included from the
# top-level CMakeLists.txt after src/node/node.cmake, whose find_package calls
# for roscpp and tf2_ros it relies on; its warnings are JK_WARNINGS, the
# top-level CMakeLists.txt's).

# model, contact, trajectory, controller: no ROS
add_library(jk_sim STATIC src/sim/simulation.cpp)
target_include_directories(jk_sim PUBLIC src/sim)
target_link_libraries(jk_sim PUBLIC jk_adapter)
target_compile_options(jk_sim PRIVATE ${JK_WARNINGS})

add_executable(jk_simulator src/sim/simulator_node.cpp)
target_include_directories(jk_simulator SYSTEM PRIVATE
  ${catkin_INCLUDE_DIRS} ${roscpp_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS})
target_link_libraries(jk_simulator jk_sim ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES})
target_compile_options(jk_simulator PRIVATE ${JK_WARNINGS})
install(TARGETS jk_simulator RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY data DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING OR BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  # plainly (also under the sanitizers) and with the counting malloc of the
  # no-allocation proof (jk_node_test, src/node/node.cmake)
  jk_node_test(test_simulation jk_sim test/test_simulation.cpp)
  # the assist loop closed in process: simulation -> estimator -> assist -> device
  jk_node_test(test_assist_loop "jk_sim;jk_estimator;jk_assist" test/test_assist_loop.cpp)
endif()
