# Data tools: `motionflow transform`, `motionflow split`.
if(MF_BUILD_APPS)
  add_library(mf_cmd_transform STATIC transform_cmd.cpp)
  target_link_libraries(mf_cmd_transform PUBLIC motionflow_apps_common CLI11::CLI11)
  target_compile_options(mf_cmd_transform PRIVATE ${MF_WARNINGS})
  add_library(mf_cmd_split STATIC split_cmd.cpp)
  target_link_libraries(mf_cmd_split PUBLIC motionflow_apps_common CLI11::CLI11)
  target_compile_options(mf_cmd_split PRIVATE ${MF_WARNINGS})
endif()
