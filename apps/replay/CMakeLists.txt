# `motionflow replay` (a motion-capture stand-in publishing demonstrations' hand samples) and
# `motionflow record` (the node's intentions, plans and status to CSV). docs/node.md.
# Need CLI11 (MF_BUILD_APPS) and the DDS transport.
if(NOT MF_BUILD_APPS OR NOT TARGET motionflow::dds)
  return()
endif()

foreach(cmd replay record)
  add_library(mf_cmd_${cmd} STATIC ${cmd}_cmd.cpp)
  target_include_directories(mf_cmd_${cmd} PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  target_link_libraries(mf_cmd_${cmd} PUBLIC motionflow_apps_common motionflow::dds motionflow::port CLI11::CLI11)
  target_link_libraries(mf_cmd_${cmd} PRIVATE motionflow_build_options)
endforeach()
