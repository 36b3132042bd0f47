# JK_VERSION: the package version, read from package.xml (the one place it
# is written); JK_SOVERSION: the ABI version in the shared libraries' soname
# (libjk_core.so.0). Included by the top-level CMakeLists.txt and by
# src/core/CMakeLists.txt when the core is built alone.
#
# The soname is an ABI counter, not the release number: 0 is the first ABI
# of jk_core and jk_adapter, at package version 0.1.0. Bump JK_SOVERSION by
# hand with any change that breaks binaries built against the previous
# release (a struct layout of include/jk/model.h, a removed function or a
# changed signature: the README's "API changes" table lists such changes);
# additions alone keep it.
file(READ "${CMAKE_CURRENT_LIST_DIR}/../package.xml" _jk_package_xml)
if(NOT _jk_package_xml MATCHES "<version>([0-9]+\\.[0-9]+\\.[0-9]+)</version>")
  message(FATAL_ERROR "no <version>X.Y.Z</version> in package.xml")
endif()
set(JK_VERSION ${CMAKE_MATCH_1})
set(JK_SOVERSION 0)
unset(_jk_package_xml)
