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
  # no-allocation proof (never under ASan: scripts/test.sh excludes *_alloc)
  foreach(name test_simulation test_simulation_alloc)
    add_executable(${name} test/test_simulation.cpp)
    target_link_libraries(${name} jk_sim GTest::gtest GTest::gtest_main pthread)
    target_include_directories(${name} PRIVATE test)
    target_compile_definitions(${name} PRIVATE JK_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    target_compile_options(${name} PRIVATE ${JK_WARNINGS})
    add_test(NAME ${name} COMMAND ${name} --gtest_output=xml:${CMAKE_BINARY_DIR}/test_results/${name}.xml)
  endforeach()
  target_compile_definitions(test_simulation_alloc PRIVATE JK_COUNT_ALLOC=1)
endif()
