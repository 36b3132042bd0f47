# joint_kinetics_node (roscpp), included from the top-level CMakeLists.txt.
# Its ROS libraries are found here by package, not through
# find_package(catkin COMPONENTS ...), which would also put them into
# catkin_LIBRARIES and so into the adapter and the tools. Its warnings
# are the tests' (JK_WARNINGS, the top-level CMakeLists.txt).
find_package(roscpp REQUIRED)
find_package(tf2_ros REQUIRED)
find_package(diagnostic_updater REQUIRED)
find_package(visualization_msgs REQUIRED)

# processing without ROS communication (message types and ros::Time only)
add_library(jk_pipeline STATIC src/node/kinetics_pipeline.cpp)
target_include_directories(jk_pipeline PUBLIC src/node)
target_include_directories(jk_pipeline SYSTEM PUBLIC
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION}
  ${catkin_INCLUDE_DIRS} ${roscpp_INCLUDE_DIRS} ${visualization_msgs_INCLUDE_DIRS})
target_link_libraries(jk_pipeline PUBLIC jk_adapter ${roscpp_LIBRARIES})
target_compile_options(jk_pipeline PRIVATE ${JK_WARNINGS})
add_dependencies(jk_pipeline ${PROJECT_NAME}_generate_messages_cpp)

add_executable(joint_kinetics_node src/node/main.cpp src/node/kinetics_node.cpp)
target_include_directories(joint_kinetics_node SYSTEM PRIVATE
  ${tf2_ros_INCLUDE_DIRS} ${diagnostic_updater_INCLUDE_DIRS})
target_link_libraries(joint_kinetics_node jk_pipeline
  ${tf2_ros_LIBRARIES} ${diagnostic_updater_LIBRARIES} ${roscpp_LIBRARIES})
target_compile_options(joint_kinetics_node PRIVATE ${JK_WARNINGS})

# end-to-end latency through the node or a relay (scripts/bench_latency.sh)
add_executable(jk_latency src/tools/jk_latency.cpp)
target_include_directories(jk_latency SYSTEM PRIVATE ${catkin_INCLUDE_DIRS} ${roscpp_INCLUDE_DIRS})
target_link_libraries(jk_latency ${catkin_LIBRARIES} ${roscpp_LIBRARIES})
target_compile_options(jk_latency PRIVATE ${JK_WARNINGS})

install(TARGETS joint_kinetics_node jk_latency RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING OR BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  # the same tests twice: plainly (also under the sanitizers), and with the
  # counting malloc of the no-allocation proof (never under ASan, which owns
  # malloc: scripts/test.sh excludes it by name); the moving-base tests are
  # built into the same programs
  foreach(name test_kinetics_pipeline test_kinetics_pipeline_alloc)
    add_executable(${name} test/test_kinetics_pipeline.cpp test/test_kinetics_pipeline_base.cpp)
    target_link_libraries(${name} jk_pipeline GTest::gtest GTest::gtest_main pthread)
    target_include_directories(${name} PRIVATE test)
    target_compile_definitions(${name} PRIVATE JK_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    target_compile_options(${name} PRIVATE ${JK_WARNINGS})
    add_test(NAME ${name} COMMAND ${name} --gtest_output=xml:${CMAKE_BINARY_DIR}/test_results/${name}.xml)
  endforeach()
  target_compile_definitions(test_kinetics_pipeline_alloc PRIVATE JK_COUNT_ALLOC=1)
endif()
