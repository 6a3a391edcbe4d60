# Tests of motionflow::dds. They really go over Cyclone DDS, on loopback only: each test case
# uses its own domain id (test_dds_local 101-119, test_dds_wire 121-139, test_dds_alloc
# 141-149) and forces the loopback configuration in code; ctest additionally sets
# CYCLONEDDS_URI to port/dds/cyclonedds-loopback.xml for every test process.
if(NOT MF_BUILD_DDS OR NOT TARGET motionflow_dds)
  return()
endif()

set(MF_DDS_TEST_ENV "CYCLONEDDS_URI=file://${MF_DDS_LOOPBACK_XML}")

# The other process of the wire tests.
add_executable(mf_dds_test_peer peer.cpp)
target_link_libraries(mf_dds_test_peer PRIVATE motionflow::dds)
target_link_libraries(mf_dds_test_peer PRIVATE motionflow_build_options)

# Like mf_add_test, plus the loopback environment and a time limit per test case.
function(mf_add_dds_test name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE mf_test_main motionflow::dds ${A_LIBS})
  target_link_libraries(${name} PRIVATE motionflow_build_options)
  target_compile_definitions(${name} PRIVATE MF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}:" DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "${MF_DDS_TEST_ENV}" TIMEOUT 120 LABELS dds)
endfunction()

mf_add_dds_test(test_dds_local SOURCES test_dds_local.cpp)
mf_add_dds_test(test_dds_wire SOURCES test_dds_wire.cpp)
target_compile_definitions(test_dds_wire PRIVATE MF_DDS_TEST_PEER="$<TARGET_FILE:mf_dds_test_peer>")
add_dependencies(test_dds_wire mf_dds_test_peer)
# The malloc interposer must not meet ASan's.
if(NOT MF_SANITIZE)
  mf_add_dds_test(test_dds_alloc SOURCES test_dds_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/alloc/alloc_counter.cpp)
  target_include_directories(test_dds_alloc PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(test_dds_alloc PRIVATE Eigen3::Eigen)
endif()
