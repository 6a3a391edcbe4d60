if(TARGET motionflow_robots)
  mf_add_test(test_kinematics SOURCES test_kinematics.cpp LIBS motionflow_robots)
  target_include_directories(test_kinematics PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()
