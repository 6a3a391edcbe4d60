# motionflow-count: regions between marker calls whose instructions toolchains/count/count-aarch64.sh
# counts under qemu-user (count_main.cpp). Built natively (so the ci stage compiles it) and in the
# aarch64 cross preset, which builds no other tool, linked statically there so libm and libc run
# at fixed addresses inside the one image; not for armhf, where nothing counts it.
if(NOT CMAKE_CROSSCOMPILING OR CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
add_executable(motionflow-count count_main.cpp)
target_link_libraries(motionflow-count PRIVATE motionflow_port motionflow_apps_common motionflow_build_options)
target_compile_definitions(motionflow-count PRIVATE MF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(CMAKE_CROSSCOMPILING)
  target_link_options(motionflow-count PRIVATE -static)
endif()
# The counter's calibration under qemu-aarch64 (about a second; the figures themselves are not
# tested): a hand-written loop of 2 N + 1 instructions must read back exactly, an empty region 0.
if(MF_BUILD_TESTS AND CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  # Testing is enabled at the top level after apps/ is added, so the test is a ctest script the
  # top-level directory includes (as catch_discover_tests does).
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/count_tests.cmake CONTENT
"add_test(count:aarch64-calibration sh ${PROJECT_SOURCE_DIR}/toolchains/count/count-aarch64.sh $<TARGET_FILE:motionflow-count> calib 1000)
set_tests_properties(count:aarch64-calibration PROPERTIES LABELS count SKIP_RETURN_CODE 77 TIMEOUT 60)
")
  set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/count_tests.cmake)
endif()
endif()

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
