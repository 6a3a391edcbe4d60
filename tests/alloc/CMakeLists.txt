# Allocation-counting tests: the interposer replaces malloc & co. for this binary only. Not with
# sanitizers (they own the allocator). Built with assertions on (NDEBUG removed) so that Eigen's
# runtime no-malloc check is active even in Release builds.
if(MF_SANITIZE)
  return()
endif()
mf_add_test(test_no_alloc SOURCES test_no_alloc.cpp alloc_counter.cpp LIBS motionflow::core motionflow_train)
target_include_directories(test_no_alloc PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(test_no_alloc PRIVATE -UNDEBUG)
mf_add_test(test_no_alloc_predict SOURCES test_no_alloc_predict.cpp alloc_counter.cpp LIBS motionflow::core motionflow_train)
target_include_directories(test_no_alloc_predict PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(test_no_alloc_predict PRIVATE -UNDEBUG)
