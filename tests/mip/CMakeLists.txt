mf_add_test(test_mip SOURCES test_mip.cpp LIBS motionflow_mip)
