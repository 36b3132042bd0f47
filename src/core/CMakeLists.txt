# The C core and its estimator: pure C11, no ROS, no C++. Builds on its own too:
#   cmake -S src/core -B build-core && cmake --build build-core
cmake_minimum_required(VERSION 3.10)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(jk_core C)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
endif()

option(JK_WERROR "Treat warnings as errors in the C core" OFF)
option(JK_SHARED "Build jk_core, jk_estimator and jk_adapter as shared libraries" ON)
if(NOT JK_VERSION)
  include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/jk_version.cmake)
endif()

if(JK_SHARED)
  set(JK_LIBRARY_TYPE SHARED)
else()
  set(JK_LIBRARY_TYPE STATIC)
endif()
# A library of the C core: C11, its warnings, the package's version and soname
# (libjk_core.so -> libjk_core.so.0 (soname) -> libjk_core.so.0.1.0).
get_filename_component(JK_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../include ABSOLUTE)
function(jk_c_library name)
  add_library(${name} ${JK_LIBRARY_TYPE} ${ARGN})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${JK_INCLUDE_DIR}> $<INSTALL_INTERFACE:include>)
  set_target_properties(${name} PROPERTIES
    C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    POSITION_INDEPENDENT_CODE ON
    VERSION ${JK_VERSION} SOVERSION ${JK_SOVERSION})
  target_compile_options(${name} PRIVATE
    -Wall -Wextra -Wpedantic -Wmissing-prototypes -Wstrict-prototypes -Wshadow
    -Wdouble-promotion -Wvla)
  # a * b + c in one rounding where the CPU has FMA (the x86-64-v3 copies of
  # JK_CLONES, or any aarch64): ISO C mode otherwise keeps them apart
  target_compile_options(${name} PRIVATE -ffp-contract=fast)
  # the AVX-512 copies of JK_CLONES (core.h) are there for the 32 registers:
  # 256-bit vectors at most, as in the AVX2 copies (jk_sincos would use
  # 512-bit ones, which lower the clock of some Intel CPUs)
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_compile_options(${name} PRIVATE -mprefer-vector-width=256)
  endif()
  if(JK_WERROR)
    target_compile_options(${name} PRIVATE -Werror)
  endif()
endfunction()

jk_c_library(jk_core
  errors.c rotation.c builder.c model.c data.c kinematics.c rnea.c crba.c aba.c
  coriolis.c induced.c energy.c integrate.c filter.c mimic.c)
target_link_libraries(jk_core PUBLIC m)
# GCC's straight-line vectorizer pairs the 3-vector arithmetic of these
# tree walks into 2-lane vectors and back, which costs more than it saves:
# jk_crba 10-15 % and jk_aba 3-6 % faster without it (jk_rnea unchanged)
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(crba.c aba.c PROPERTIES COMPILE_OPTIONS -fno-tree-slp-vectorize)
endif()

# The estimator (include/jk/estimator.h): the node's causal pipeline for a
# control loop, its own library on jk_core: a loop that calls only the
# dynamics (jk_rnea at its own rate) links none of it, and the estimator
# can change its ABI without the core's.
jk_c_library(jk_estimator estimator.c)
target_link_libraries(jk_estimator PUBLIC jk_core)

# The assist controller (include/jk/assist.h): an example exoskeleton
# controller on the estimator's biological moments. It needs only the core
# (the moments come in as arrays), so a loop with its own estimate links it
# without the estimator.
jk_c_library(jk_assist assist.c)
target_link_libraries(jk_assist PUBLIC jk_core)
