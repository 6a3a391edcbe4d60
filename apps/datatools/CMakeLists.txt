# Data tools: `motionflow transform`.
if(MF_BUILD_APPS)
  add_library(mf_cmd_transform STATIC transform_cmd.cpp)
  target_link_libraries(mf_cmd_transform PUBLIC motionflow_apps_common CLI11::CLI11)
  target_compile_options(mf_cmd_transform PRIVATE ${MF_WARNINGS})
endif()
