# The model format described once: a dummy section added to format::kSections in a test build
# (MF_MODEL_TEST_SECTION) round-trips through the writer and the loader. The binary compiles its
# own copies of the loader's and the writer's sources with the definition and links neither
# motionflow::core nor motionflow_train, so no other target sees the extra section. A folder of
# its own: the Cortex-M7 runner builds every tests/core/*.cpp into its image.
mf_add_test(test_model_section
            SOURCES test_model_section.cpp ${PROJECT_SOURCE_DIR}/core/src/model.cpp ${PROJECT_SOURCE_DIR}/core/src/status.cpp
                    ${PROJECT_SOURCE_DIR}/apps/train/model_writer.cpp ${PROJECT_SOURCE_DIR}/apps/train/preprocess.cpp
            LIBS Eigen3::Eigen)
target_compile_definitions(test_model_section PRIVATE MF_MODEL_TEST_SECTION EIGEN_MPL2_ONLY)
target_include_directories(test_model_section PRIVATE ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/apps
                                                      ${PROJECT_SOURCE_DIR}/tests)
