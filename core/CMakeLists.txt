# motionflow::core - the numerics. No OS, no heap, no exceptions, no RTTI, no iostream.
file(GLOB MF_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(motionflow_core STATIC ${MF_CORE_SOURCES})
add_library(motionflow::core ALIAS motionflow_core)
set_target_properties(motionflow_core PROPERTIES OUTPUT_NAME motionflow_core EXPORT_NAME core)
target_include_directories(motionflow_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(motionflow_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:motionflow_build_options>)
target_compile_features(motionflow_core PUBLIC cxx_std_17)
# Eigen must never allocate behind our back in the core; fixed-size types only.
target_compile_definitions(motionflow_core PUBLIC EIGEN_MPL2_ONLY)
# The core's own sources without exceptions and RTTI; its header templates are checked the same
# way for every preset by header_check/ (a consumer may build with or without them).
target_compile_options(motionflow_core PRIVATE -fno-exceptions -fno-rtti)
# Lanes (lanes.hpp) of 4 doubles are 32-byte vectors. Every function on them is always inlined,
# so no call passes one, and GCC's -Wpsabi note (such a call's convention differs without AVX)
# does not apply: off for the core and its consumers.
target_compile_options(motionflow_core PUBLIC $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)
# The deterministic configuration reaches a consumer compiling the core's headers too.
if(MF_DETERMINISTIC)
  target_compile_options(motionflow_core PUBLIC -ffp-contract=off)
  target_compile_definitions(motionflow_core PUBLIC MF_DETERMINISTIC=1 EIGEN_DONT_VECTORIZE)
endif()
# The random number generator gives the same bits on every platform: no FMA contraction there.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/rng.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

if(MF_HEADER_CHECK)
  add_subdirectory(header_check)
endif()
