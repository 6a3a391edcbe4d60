# Unit tests of the node's logic (apps/node/node_logic.*) with a fake transport and clock: no
# DDS. test_node_alloc counts heap allocations in the steady-state loop with the interposer of
# tests/alloc (not with sanitizers, which own the allocator).
if(NOT TARGET motionflow_node_logic)
  return()
endif()

mf_add_test(test_node_logic SOURCES test_node_logic.cpp
  LIBS motionflow_node_logic motionflow_apps_common)
target_include_directories(test_node_logic PRIVATE ${PROJECT_SOURCE_DIR}/apps)

if(NOT MF_SANITIZE)
  mf_add_test(test_node_alloc SOURCES test_node_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/alloc/alloc_counter.cpp
    LIBS motionflow_node_logic motionflow_apps_common)
  target_include_directories(test_node_alloc PRIVATE ${PROJECT_SOURCE_DIR}/apps ${PROJECT_SOURCE_DIR}/tests
    ${PROJECT_SOURCE_DIR}/tests/alloc)
endif()
