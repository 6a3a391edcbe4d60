# The controller node (docs/node.md): its logic as a library without DDS (motionflow_node_logic,
# tested by tests/node with a fake transport) and the executable motionflow-node (logic +
# Cyclone DDS transport). Desktop/SBC only: built with MF_BUILD_APPS.
if(NOT MF_BUILD_APPS)
  return()
endif()

add_library(motionflow_node_logic STATIC node_logic.cpp)
target_include_directories(motionflow_node_logic PUBLIC ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(motionflow_node_logic PUBLIC motionflow::core motionflow::port Eigen3::Eigen)
target_compile_options(motionflow_node_logic PRIVATE ${MF_WARNINGS})
if(MF_WERROR)
  target_compile_options(motionflow_node_logic PRIVATE -Werror)
endif()

if(TARGET motionflow::dds)
  add_executable(motionflow-node main.cpp dds_transport.cpp)
  target_link_libraries(motionflow-node PRIVATE motionflow_node_logic motionflow::dds motionflow::port CLI11::CLI11)
  target_compile_options(motionflow-node PRIVATE ${MF_WARNINGS})
  if(MF_WERROR)
    target_compile_options(motionflow-node PRIVATE -Werror)
  endif()
endif()
