mf_add_test(test_core SOURCES test_status.cpp test_recognition.cpp test_model_file.cpp test_rng.cpp test_observed_motion.cpp
            test_predictor.cpp test_portable_math.cpp LIBS motionflow::core motionflow_train)
target_include_directories(test_core PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# The portable math's bit pattern test holds in every configuration: no contraction in its file.
set_source_files_properties(test_portable_math.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# The model format described once: a dummy section added to format::kSections in a test build
# (MF_MODEL_TEST_SECTION) round-trips through the writer and the loader. The binary compiles its
# own copies of the loader's and the writer's sources with the definition and links neither
# motionflow::core nor motionflow_train, so no other target sees the extra section.
mf_add_test(test_model_section
            SOURCES test_model_section.cpp ${PROJECT_SOURCE_DIR}/core/src/model.cpp ${PROJECT_SOURCE_DIR}/core/src/status.cpp
                    ${PROJECT_SOURCE_DIR}/apps/train/model_writer.cpp ${PROJECT_SOURCE_DIR}/apps/train/preprocess.cpp
            LIBS Eigen3::Eigen)
target_compile_definitions(test_model_section PRIVATE MF_MODEL_TEST_SECTION EIGEN_MPL2_ONLY)
target_include_directories(test_model_section PRIVATE ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/apps
                                                      ${PROJECT_SOURCE_DIR}/tests)
