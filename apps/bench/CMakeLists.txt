# motionflow-bench: figures for the run-time path (not a test).
if(NOT MF_BUILD_APPS)
  return()
endif()
add_executable(motionflow-bench bench.cpp bound.cpp)
target_link_libraries(motionflow-bench PRIVATE motionflow_port motionflow_apps_common)
target_compile_definitions(motionflow-bench PRIVATE MF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(motionflow-bench PRIVATE motionflow_build_options)

# motionflow-bench-math: one call of the portable exp/log/sincos beside libm's (docs/determinism.md).
add_executable(motionflow-bench-math math_cost.cpp)
target_link_libraries(motionflow-bench-math PRIVATE motionflow::core motionflow_build_options)
