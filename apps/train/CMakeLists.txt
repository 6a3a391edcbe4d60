# The offline trainer (desktop): preprocessing, GP fitting, clustering, model file writing.
add_library(motionflow_train STATIC model_writer.cpp preprocess.cpp)
target_include_directories(motionflow_train PUBLIC ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(motionflow_train PUBLIC motionflow_apps_common motionflow::core Eigen3::Eigen)
target_compile_options(motionflow_train PRIVATE ${MF_WARNINGS})
