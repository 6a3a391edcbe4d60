# The controller (docs/node.md, docs/architecture.md): the run-time layer between the core and
# the wire. Library motionflow_controller: sample queue, timing statistics, hysteresis, plan
# worker, the node's state machine, and its Cyclone DDS transport. It speaks the transport's
# message vocabulary (motionflow/dds/convert.hpp); tests/node drive it with a fake transport.
# The executable motionflow-node (apps/node) is this library plus the command line.
if(NOT MF_BUILD_APPS OR NOT TARGET motionflow::dds)
  return()
endif()

add_library(motionflow_controller STATIC
  src/counters.cpp
  src/dds_transport.cpp
  src/hysteresis.cpp
  src/node.cpp
  src/node_status.cpp
  src/plan_following.cpp
  src/plan_worker.cpp
  src/sample_queue.cpp
  src/timing_stats.cpp)
add_library(motionflow::controller ALIAS motionflow_controller)
target_include_directories(motionflow_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(motionflow_controller PUBLIC motionflow::core motionflow::port motionflow::dds Eigen3::Eigen)
target_link_libraries(motionflow_controller PRIVATE motionflow_build_options)
