# mftConfig.cmake - find_package(mft) for an installed mft.h.
# Gives the INTERFACE target mft::mft (include path, libm) and
# mft::lapacke (mft::mft plus MFT_USE_LAPACKE and -llapacke).
# Installed as <prefix>/share/cmake/mft/mftConfig.cmake.
get_filename_component(_mft_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
if(NOT TARGET mft::mft)
  add_library(mft::mft INTERFACE IMPORTED)
  set_target_properties(mft::mft PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mft_prefix}/include")
  if(NOT WIN32)
    set_property(TARGET mft::mft APPEND PROPERTY INTERFACE_LINK_LIBRARIES m)
  endif()
endif()
if(NOT TARGET mft::lapacke)
  add_library(mft::lapacke INTERFACE IMPORTED)
  set_target_properties(mft::lapacke PROPERTIES
    INTERFACE_COMPILE_DEFINITIONS MFT_USE_LAPACKE
    INTERFACE_LINK_LIBRARIES "mft::mft;lapacke")
endif()
set(mft_INCLUDE_DIR "${_mft_prefix}/include")
unset(_mft_prefix)
