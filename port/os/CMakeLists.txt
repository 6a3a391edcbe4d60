# OS services for the controller and tools: model files at boot, clocks (POSIX).
add_library(motionflow_port STATIC src/model_file.cpp)
add_library(motionflow::port ALIAS motionflow_port)
target_include_directories(motionflow_port PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(motionflow_port PUBLIC motionflow::core)
target_compile_options(motionflow_port PRIVATE ${MF_WARNINGS})
