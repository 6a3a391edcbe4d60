# The offline trainer (desktop): preprocessing, GP fitting, clustering, model file writing.
add_library(motionflow_train STATIC model_writer.cpp preprocess.cpp clustering.cpp trainer.cpp planning_train.cpp prediction_train.cpp)
target_include_directories(motionflow_train PUBLIC ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(motionflow_train PUBLIC motionflow_apps_common motionflow::core Eigen3::Eigen)
target_link_libraries(motionflow_train PRIVATE motionflow_build_options)

if(MF_BUILD_APPS AND TARGET motionflow_robots)
  add_library(mf_cmd_train STATIC train_cmd.cpp)
  target_link_libraries(mf_cmd_train PUBLIC motionflow_train motionflow_robots motionflow::port CLI11::CLI11)
  target_link_libraries(mf_cmd_train PRIVATE motionflow_build_options)
  add_library(mf_cmd_inspect ALIAS mf_cmd_train)
endif()
