# End-to-end tests (label e2e): motionflow-node, `motionflow record` and `motionflow replay` as
# separate processes over Cyclone DDS on loopback only. Domain ids 150-159 and 180, one per test case.
# Every process gets CYCLONEDDS_URI: from ctest (port/dds/cyclonedds-loopback.xml), overridden by
# the driver with the loopback XML of the test's domain, plus --loopback on every command line.
if(NOT MF_BUILD_APPS OR NOT TARGET motionflow-node OR NOT TARGET motionflow OR NOT TARGET mf_cmd_replay
   OR NOT TARGET mf_cmd_record OR NOT TARGET mf_dds_test_peer)
  return()
endif()

add_executable(test_e2e test_e2e.cpp)
target_link_libraries(test_e2e PRIVATE mf_test_main motionflow::dds motionflow::port motionflow_apps_common)
target_include_directories(test_e2e PRIVATE ${PROJECT_SOURCE_DIR}/apps ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_e2e PRIVATE motionflow_build_options)
target_compile_definitions(test_e2e PRIVATE
  MF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  MF_NODE_EXE="$<TARGET_FILE:motionflow-node>"
  MF_TOOL_EXE="$<TARGET_FILE:motionflow>"
  MF_DDS_PEER_EXE="$<TARGET_FILE:mf_dds_test_peer>")
add_dependencies(test_e2e motionflow-node motionflow mf_dds_test_peer)
catch_discover_tests(test_e2e TEST_PREFIX "test_e2e:" DISCOVERY_TIMEOUT 120
  PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${MF_DDS_LOOPBACK_XML}" TIMEOUT 300 LABELS e2e)
