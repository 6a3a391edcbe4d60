mf_add_test(test_core SOURCES test_status.cpp LIBS motionflow::core)
