# Fixture regression (docs/fixtures.md): the fixture models loaded as on the controller against the
# golden recognition outputs, and the four-mode clustering / early-recognition check. Built on
# every hosted target (cross builds too: motionflow_port and motionflow_train exist there; the
# fixtures are read from MF_SOURCE_DIR).
mf_add_test(test_regression SOURCES test_regression.cpp LIBS motionflow_port motionflow_train)
target_include_directories(test_regression PRIVATE ${PROJECT_SOURCE_DIR}/tests)
