# The C core: pure C11, no ROS, no C++. Builds on its own too:
#   cmake -S src/core -B build-core && cmake --build build-core
cmake_minimum_required(VERSION 3.10)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(jk_core C)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
endif()

option(JK_WERROR "Treat warnings as errors in the C core" OFF)

add_library(jk_core STATIC
  errors.c rotation.c builder.c model.c data.c kinematics.c rnea.c crba.c aba.c
  coriolis.c induced.c energy.c integrate.c filter.c mimic.c)
target_include_directories(jk_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
set_target_properties(jk_core PROPERTIES
  C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  POSITION_INDEPENDENT_CODE ON)
target_compile_options(jk_core PRIVATE
  -Wall -Wextra -Wpedantic -Wmissing-prototypes -Wstrict-prototypes -Wshadow
  -Wdouble-promotion -Wvla)
if(JK_WERROR)
  target_compile_options(jk_core PRIVATE -Werror)
endif()
target_link_libraries(jk_core PUBLIC m)
