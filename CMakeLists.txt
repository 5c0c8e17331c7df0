# CMake for mft.h (header-only). Two ways in:
#   add_subdirectory(path/to/mft)       then target_link_libraries(app PRIVATE mft::mft)
#   find_package(mft 0.2 REQUIRED)      after `make install` or `cmake --install`
# mft::mft carries the include path and libm; with -DMFT_USE_LAPACKE=ON
# (or the installed target mft::lapacke) it adds MFT_USE_LAPACKE and -llapacke.
# One file in your program must #define MFT_IMPLEMENTATION before the include.
cmake_minimum_required(VERSION 3.14)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR AND CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  message(FATAL_ERROR "mft: configure out of source (cmake -S . -B build): an in-source build would overwrite the Makefile")
endif()
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/mft.h" _mft_v REGEX "^#define MFT_VERSION_STRING")
string(REGEX REPLACE ".*\"([0-9.]+)\".*" "\\1" MFT_VERSION "${_mft_v}")
project(mft VERSION ${MFT_VERSION} LANGUAGES C)

option(MFT_USE_LAPACKE "mft::mft uses the LAPACKE back ends" OFF)
add_library(mft INTERFACE)
add_library(mft::mft ALIAS mft)
target_include_directories(mft INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
if(NOT WIN32)
  target_link_libraries(mft INTERFACE m)
endif()
if(MFT_USE_LAPACKE)
  target_compile_definitions(mft INTERFACE MFT_USE_LAPACKE)
  target_link_libraries(mft INTERFACE lapacke)
endif()

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  # top-level project: the same layout as `make install`
  set(VERSION ${MFT_VERSION})
  set(PREFIX ${CMAKE_INSTALL_PREFIX})
  configure_file(packaging/mftConfigVersion.cmake.in mftConfigVersion.cmake @ONLY)
  configure_file(packaging/mft.pc.in mft.pc @ONLY)
  configure_file(packaging/mft-lapacke.pc.in mft-lapacke.pc @ONLY)
  install(FILES mft.h DESTINATION include)
  install(FILES packaging/mftConfig.cmake "${CMAKE_CURRENT_BINARY_DIR}/mftConfigVersion.cmake"
          DESTINATION share/cmake/mft)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/mft.pc" "${CMAKE_CURRENT_BINARY_DIR}/mft-lapacke.pc"
          DESTINATION share/pkgconfig)
endif()
