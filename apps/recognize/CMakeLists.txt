# `motionflow recognize` (mf_cmd_recognize): early recognition of demos with the core's streaming
# recognizer, model loaded through motionflow_port as on the controller. recognize/early_recognition.hpp is
# header-only and also used by tests/regression (on every target, without the CLI).
if(MF_BUILD_APPS)
  add_library(mf_cmd_recognize STATIC recognize_cmd.cpp)
  target_link_libraries(mf_cmd_recognize PUBLIC motionflow_port motionflow_apps_common CLI11::CLI11)
  target_link_libraries(mf_cmd_recognize PRIVATE motionflow_build_options)
endif()

# `motionflow plan` (mf_cmd_plan): one plan per demo with the core's recognizer, predictor and
# planner (recognize/plan_golden.hpp, header-only, shared with tests/regression like the above).
if(MF_BUILD_APPS)
  add_library(mf_cmd_plan STATIC plan_cmd.cpp)
  target_link_libraries(mf_cmd_plan PUBLIC mf_cmd_recognize)
  target_link_libraries(mf_cmd_plan PRIVATE motionflow_build_options)
endif()
