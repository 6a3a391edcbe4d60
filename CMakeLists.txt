cmake_minimum_required(VERSION 3.21...3.25)
project(motionflow VERSION 0.1.0 DESCRIPTION "Nonparametric motion flow model for human-robot cooperation" LANGUAGES C CXX)

# Only as the top-level project: a default build type (a parent project keeps its own).
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (default Release)" FORCE)
endif()

# Bare-metal targets (Cortex-M7) build the core and the MCU image only.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(MF_BARE_METAL ON)
else()
  set(MF_BARE_METAL OFF)
endif()

# Tests, tools, DDS, install rules and the header check default to ON only when motionflow is the
# top-level project: a consumer using add_subdirectory(motionflow) gets motionflow::core and
# motionflow::port alone (and what it turns on).
option(MF_WERROR "Treat warnings as errors (every target linking motionflow_build_options)" OFF)
option(MF_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MF_BUILD_TESTS "Build the Catch2 test suite" ${PROJECT_IS_TOP_LEVEL})
option(MF_BUILD_APPS "Build the desktop tools and the node" ${PROJECT_IS_TOP_LEVEL})
option(MF_BUILD_DDS "Build the Cyclone DDS transport (motionflow::dds) and the node" ${PROJECT_IS_TOP_LEVEL})
option(MF_BUILD_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(MF_HEADER_CHECK "Compile every core header on its own, -fno-exceptions -fno-rtti, every preset (core/header_check)" ${PROJECT_IS_TOP_LEVEL})
option(MF_INSTALL "Generate the install rules and the package config" ${PROJECT_IS_TOP_LEVEL})
option(MF_DETERMINISTIC "The same bits on every target: no FMA contraction, no Eigen SIMD (docs/determinism.md)" OFF)
set(MF_ARCH_FLAGS "" CACHE STRING
    "Code generation flags for the controller's vector unit, e.g. -march=haswell (x86-64 AVX2 + FMA), -mcpu=cortex-a72 (aarch64); empty: the toolchain's portable default (x86-64: SSE2)")

# motionflow_build_options: what every motionflow target is compiled with, linked PRIVATE
# (installed targets: PRIVATE $<BUILD_INTERFACE:motionflow_build_options>; it is not installed or
# exported). C++17 without extensions, our warnings on C++ sources (C sources, e.g. the
# idlc-generated ones, compile as they come), -Werror with MF_WERROR. Nothing here reaches a
# consumer: motionflow::core states cxx_std_17 as its own usage requirement.
set(CMAKE_CXX_EXTENSIONS OFF)  # this project's targets only (a variable: a parent is not affected)
set(MF_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow)  # used only here: link the target
add_library(motionflow_build_options INTERFACE)
target_compile_features(motionflow_build_options INTERFACE cxx_std_17)
target_compile_options(motionflow_build_options INTERFACE
  "$<$<COMPILE_LANGUAGE:CXX>:${MF_WARNINGS}>"
  "$<$<AND:$<BOOL:${MF_WERROR}>,$<COMPILE_LANGUAGE:CXX>>:-Werror>")

# float-cast-overflow (a double out of an integer's range cast to it) is not part of GCC's
# "undefined" group; both compilers take it by this name.
if(MF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# 64-bit file offsets and inode numbers on 32-bit Linux (armhf): without it stat/readdir fail with
# EOVERFLOW on a file system with large inode numbers (seen under qemu-arm on a 64-bit host), and
# the output-file checks would refuse to write. No effect on 64-bit targets.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_compile_definitions(_FILE_OFFSET_BITS=64)
endif()

# The deterministic configuration (docs/determinism.md): every translation unit of the project
# without multiply-add contraction and with Eigen's explicit SIMD off, so a result depends only on
# the source's order of operations, not on the target's vector or FMA units. motionflow::core
# also carries it as a usage requirement for consumers (core/CMakeLists.txt).
if(MF_DETERMINISTIC)
  add_compile_options(-ffp-contract=off)
  add_compile_definitions(MF_DETERMINISTIC=1 EIGEN_DONT_VECTORIZE)
endif()

# The controller's vector unit (docs/building.md "Target CPU"): every translation unit, so the core's
# header templates are compiled for it in the tools and tests too. The default stays portable.
if(MF_ARCH_FLAGS)
  separate_arguments(_mf_arch_flags UNIX_COMMAND "${MF_ARCH_FLAGS}")
  add_compile_options(${_mf_arch_flags})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(GNUInstallDirs)

add_subdirectory(core)

if(MF_BARE_METAL)
  enable_testing()  # toolchains/mcu adds the QEMU run as a ctest test
  add_subdirectory(toolchains/mcu)
  return()
endif()

add_subdirectory(port)
# apps/ builds its libraries (CSV, trainer, MIP: used by the tests on every target) when anything
# here needs them; MF_BUILD_APPS adds the executables and their CLI.
if(MF_BUILD_APPS OR MF_BUILD_TESTS OR MF_BUILD_FUZZ)
  add_subdirectory(apps)
endif()
if(MF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(MF_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ---- install / package config (MF_INSTALL) ---------------------------------------------------
# motionflow::core and motionflow::port (port/os: model files at boot, clocks), their headers
# under include/motionflow/, and motionflowConfig.cmake (finds Eigen3 for the consumer).
if(NOT MF_INSTALL)
  return()
endif()
include(CMakePackageConfigHelpers)
install(TARGETS motionflow_core motionflow_port EXPORT motionflowTargets  # include dirs: their INSTALL_INTERFACE
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core/include/motionflow port/os/include/motionflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT motionflowTargets NAMESPACE motionflow:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionflow)
configure_package_config_file(cmake/motionflowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/motionflowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionflow)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/motionflowConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/motionflowConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/motionflowConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionflow)
