# Catch2 v2 tests. The test main is our own TU (Debian's Catch2WithMain is an x86-64 archive,
# unusable in cross builds).
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(mf_test_main STATIC test_main.cpp)
# Catch2's runner is not code under test and the slowest TU of every build (~2 min under
# ASan+UBSan at -O2 -g, ~13 s at -O1 without): build it at -O1, without sanitizers.
set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS "-O1;-fno-sanitize=all")
target_link_libraries(mf_test_main PUBLIC Catch2::Catch2)

# mf_add_test(name SOURCES ... LIBS ...): one Catch2 binary, its cases discovered into ctest.
function(mf_add_test name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE mf_test_main ${A_LIBS})
  target_link_libraries(${name} PRIVATE motionflow_build_options)
  target_compile_definitions(${name} PRIVATE MF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}:" DISCOVERY_TIMEOUT 120)
endfunction()

file(GLOB MF_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(f ${MF_TEST_CMAKE})
  get_filename_component(d ${f} DIRECTORY)
  add_subdirectory(${d})
endforeach()
