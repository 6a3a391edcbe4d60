# OS services for the controller and tools: model files at boot, clocks, stop signals, safe output
# files, the kernel's UDP drop counts (POSIX; the drop counts Linux).
add_library(motionflow_port STATIC src/model_file.cpp src/clock.cpp src/stop_signal.cpp src/output_file.cpp src/read_file.cpp
                                   src/socket_drops.cpp)
add_library(motionflow::port ALIAS motionflow_port)
set_target_properties(motionflow_port PROPERTIES EXPORT_NAME port)  # installed: motionflow::port
target_include_directories(motionflow_port PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(motionflow_port PUBLIC motionflow::core PRIVATE $<BUILD_INTERFACE:motionflow_build_options>)
