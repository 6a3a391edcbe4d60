mf_add_test(test_core SOURCES test_status.cpp test_recognition.cpp test_model_file.cpp test_rng.cpp test_observed_motion.cpp
            test_predictor.cpp test_portable_math.cpp LIBS motionflow::core motionflow_train)
target_include_directories(test_core PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# The portable math's bit pattern test holds in every configuration: no contraction in its file.
set_source_files_properties(test_portable_math.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

