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
target_link_libraries(jk_pipeline PUBLIC jk_adapter jk_estimator ${roscpp_LIBRARIES})
target_compile_options(jk_pipeline PRIVATE ${JK_WARNINGS})
add_dependencies(jk_pipeline ${PROJECT_NAME}_generate_messages_cpp)

# the ROS side, shared by the executable and the nodelet library
add_library(jk_node STATIC src/node/kinetics_node.cpp)
target_include_directories(jk_node SYSTEM PUBLIC ${tf2_ros_INCLUDE_DIRS} ${diagnostic_updater_INCLUDE_DIRS})
target_link_libraries(jk_node PUBLIC jk_pipeline ${tf2_ros_LIBRARIES} ${diagnostic_updater_LIBRARIES}
  ${roscpp_LIBRARIES})
target_compile_options(jk_node PRIVATE ${JK_WARNINGS})
# both are linked into the nodelet's shared library
set_target_properties(jk_pipeline jk_node PROPERTIES POSITION_INDEPENDENT_CODE ON)

# the process set-up of the streaming programs (process.h)
add_library(jk_process STATIC src/node/process.cpp)
target_include_directories(jk_process PUBLIC src/node)
target_include_directories(jk_process SYSTEM PUBLIC ${roscpp_INCLUDE_DIRS})
target_link_libraries(jk_process PUBLIC ${roscpp_LIBRARIES})
target_compile_options(jk_process PRIVATE ${JK_WARNINGS})

add_executable(joint_kinetics_node src/node/main.cpp)
target_link_libraries(joint_kinetics_node jk_node jk_process)
target_compile_options(joint_kinetics_node PRIVATE ${JK_WARNINGS})

# the nodelets (nodelet_plugins.xml): pluginlib finds the libraries in the
# devel or install space's lib/
find_package(nodelet REQUIRED)
find_package(pluginlib REQUIRED)
add_library(jk_nodelet SHARED src/node/kinetics_nodelet.cpp)
target_include_directories(jk_nodelet SYSTEM PRIVATE ${nodelet_INCLUDE_DIRS} ${pluginlib_INCLUDE_DIRS})
target_link_libraries(jk_nodelet jk_node ${nodelet_LIBRARIES})
target_compile_options(jk_nodelet PRIVATE ${JK_WARNINGS})

# end-to-end latency through the node or a relay (scripts/bench_latency.sh),
# as a process and as a nodelet
add_library(jk_latency_probe STATIC src/tools/latency_probe.cpp)
target_include_directories(jk_latency_probe PUBLIC src/tools PRIVATE include)  # include: JK_EST_BREAK_INTERVALS
target_include_directories(jk_latency_probe SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${roscpp_INCLUDE_DIRS})
target_link_libraries(jk_latency_probe PUBLIC ${catkin_LIBRARIES} ${roscpp_LIBRARIES})
target_compile_options(jk_latency_probe PRIVATE ${JK_WARNINGS})
set_target_properties(jk_latency_probe PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_executable(jk_latency src/tools/jk_latency.cpp)
target_link_libraries(jk_latency jk_latency_probe)
target_compile_options(jk_latency PRIVATE ${JK_WARNINGS})
add_library(jk_latency_nodelet SHARED src/tools/latency_nodelet.cpp)
target_include_directories(jk_latency_nodelet SYSTEM PRIVATE ${nodelet_INCLUDE_DIRS} ${pluginlib_INCLUDE_DIRS})
target_link_libraries(jk_latency_nodelet jk_latency_probe ${nodelet_LIBRARIES})
target_compile_options(jk_latency_nodelet PRIVATE ${JK_WARNINGS})

install(TARGETS joint_kinetics_node jk_latency RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS jk_nodelet jk_latency_nodelet LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING OR BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  # each test program twice: plainly (also under the sanitizers), and with
  # the counting malloc of the no-allocation proof as NAME_alloc (never under
  # ASan, which owns malloc: scripts/test.sh excludes it by name)
  function(jk_node_test name lib)
    foreach(exe ${name} ${name}_alloc)
      add_executable(${exe} ${ARGN})
      target_link_libraries(${exe} ${lib} GTest::gtest GTest::gtest_main pthread)
      target_include_directories(${exe} PRIVATE test)
      target_compile_definitions(${exe} PRIVATE JK_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
      target_compile_options(${exe} PRIVATE ${JK_WARNINGS})
      add_test(NAME ${exe} COMMAND ${exe} --gtest_output=xml:${CMAKE_BINARY_DIR}/test_results/${exe}.xml)
    endforeach()
    target_compile_definitions(${name}_alloc PRIVATE JK_COUNT_ALLOC=1)
  endfunction()
  # the moving-base tests are built into the same programs
  jk_node_test(test_kinetics_pipeline jk_pipeline test/test_kinetics_pipeline.cpp test/test_kinetics_pipeline_base.cpp)
  jk_node_test(test_message_pool jk_node test/test_message_pool.cpp)
  # glibc's heap only: ASan owns malloc (mallopt and mallinfo2 do nothing there)
  if(NOT JK_SANITIZE)
    add_executable(test_process test/test_process.cpp)
    target_link_libraries(test_process jk_process GTest::gtest GTest::gtest_main pthread)
    target_compile_options(test_process PRIVATE ${JK_WARNINGS})
    add_test(NAME test_process COMMAND test_process --gtest_output=xml:${CMAKE_BINARY_DIR}/test_results/test_process.xml)
  endif()
endif()
