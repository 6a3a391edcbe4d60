# motionflow-node (docs/node.md): the controller (apps/controller) with its command line.
# Desktop/SBC only: built with MF_BUILD_APPS and the DDS transport.
if(NOT TARGET motionflow_controller)
  return()
endif()

add_executable(motionflow-node main.cpp)
target_link_libraries(motionflow-node PRIVATE motionflow::controller CLI11::CLI11)
target_link_libraries(motionflow-node PRIVATE motionflow_build_options)
