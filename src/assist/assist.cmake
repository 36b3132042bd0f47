# jk_assist (included from the top-level CMakeLists.txt after src/node/node.cmake,
# whose jk_node it builds on): the assist controller of the C core (library
# jk_assist) acting in process on joint_kinetics_node's outputs. The target
# is jk_assist_node (jk_assist is the library's), the program jk_assist.
add_executable(jk_assist_node src/assist/assist_node.cpp)
set_target_properties(jk_assist_node PROPERTIES OUTPUT_NAME jk_assist)
target_link_libraries(jk_assist_node jk_node jk_assist)
target_compile_options(jk_assist_node PRIVATE ${JK_WARNINGS})
install(TARGETS jk_assist_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
