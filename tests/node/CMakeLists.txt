# Unit tests of the controller (apps/controller) with a fake transport and clock: no DDS
# traffic. test_node_alloc counts heap allocations in the steady-state loop with the interposer
# of tests/alloc (not with sanitizers, which own the allocator).
if(NOT TARGET motionflow_controller)
  return()
endif()

mf_add_test(test_node SOURCES test_node.cpp
  LIBS motionflow_controller motionflow_apps_common)
target_include_directories(test_node PRIVATE ${PROJECT_SOURCE_DIR}/tests)

if(NOT MF_SANITIZE)
  mf_add_test(test_node_alloc SOURCES test_node_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/alloc/alloc_counter.cpp
    LIBS motionflow_controller motionflow_apps_common)
  target_include_directories(test_node_alloc PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/tests/alloc)
endif()
