# Desktop tools and the controller node. Apps may allocate and throw; the core may not.
# Libraries here are built on every hosted target (the tests use them, also in cross builds);
# executables and subcommand libraries (mf_cmd_*, which need CLI11) only with MF_BUILD_APPS.
if(MF_BUILD_APPS)
  find_package(CLI11 REQUIRED)
endif()

add_library(motionflow_apps_common STATIC common/demos_csv.cpp common/atomic_file.cpp common/model_io.cpp common/bounded_read.cpp common/kmeans.cpp)
target_include_directories(motionflow_apps_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(motionflow_apps_common PUBLIC motionflow::core Eigen3::Eigen PRIVATE motionflow::port)
target_link_libraries(motionflow_apps_common PRIVATE motionflow_build_options)

# Subcommand libraries (mf_cmd_<name>) and other app parts; `motionflow` itself comes last so
# that it sees every mf_cmd_* target.
foreach(sub synth mip robots train recognize eval datatools replay controller node bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
if(MF_BUILD_APPS)
  add_subdirectory(motionflow)
endif()
