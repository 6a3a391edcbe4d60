# Parts of `motionflow eval` with known answers (apps/eval; hosted builds with the eval library).
if(TARGET motionflow_eval)
  mf_add_test(test_eval SOURCES test_hull.cpp LIBS motionflow_eval)
endif()
