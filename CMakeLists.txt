cmake_minimum_required(VERSION 3.20)
project(motionflow VERSION 0.1.0 DESCRIPTION "Nonparametric motion flow model for human-robot cooperation" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# Bare-metal targets (Cortex-M7) build the core and the MCU image only.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(MF_BARE_METAL ON)
else()
  set(MF_BARE_METAL OFF)
endif()

option(MF_WERROR "Treat warnings as errors in core/" OFF)
option(MF_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MF_BUILD_TESTS "Build the Catch2 test suite" ON)
option(MF_BUILD_APPS "Build the desktop tools and the node" ON)
option(MF_BUILD_DDS "Build the Cyclone DDS transport and the node" ON)
option(MF_BUILD_FUZZ "Build libFuzzer targets (clang only)" OFF)

set(MF_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow)

if(MF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(core)

if(MF_BARE_METAL)
  enable_testing()  # toolchains/mcu adds the QEMU run as a ctest test
  add_subdirectory(toolchains/mcu)
  return()
endif()

add_subdirectory(port)
# apps/ always builds its libraries (CSV, trainer, MIP: used by the tests on every target);
# MF_BUILD_APPS adds the executables and their CLI.
add_subdirectory(apps)
if(MF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(MF_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ---- install / package config -------------------------------------------------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS motionflow_core EXPORT motionflowTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY core/include/motionflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT motionflowTargets NAMESPACE motionflow:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionflow)
configure_package_config_file(cmake/motionflowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/motionflowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionflow)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/motionflowConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/motionflowConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/motionflowConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/motionflow)
