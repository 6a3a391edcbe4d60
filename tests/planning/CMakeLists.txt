# Planning: kinematics of the bundled URDFs (host: urdfdom) and the planner over the fixture
# model as the controller loads it (every target).
mf_add_test(test_planner SOURCES test_planner.cpp LIBS motionflow_port motionflow_apps_common)
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# Partner prediction with trained models: the planner's predicted prior, the fixture predictor,
# the trainer's leave-one-out calibration (a Cartesian robot: no URDF, every target).
mf_add_test(test_prediction SOURCES test_prediction.cpp LIBS motionflow_port motionflow_apps_common motionflow_train)
target_include_directories(test_prediction PRIVATE ${PROJECT_SOURCE_DIR}/tests)
if(TARGET motionflow_robots)
  mf_add_test(test_kinematics SOURCES test_kinematics.cpp LIBS motionflow_robots)
  target_include_directories(test_kinematics PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  mf_add_test(test_planning_train SOURCES test_planning_train.cpp LIBS motionflow_robots)
  target_include_directories(test_planning_train PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()
