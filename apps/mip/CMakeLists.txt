# Baseline: mixture of interaction primitives (docs/mip.md).
add_library(motionflow_mip STATIC mip.cpp promp.cpp gmm.cpp conditioning.cpp tune.cpp)
target_include_directories(motionflow_mip PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(motionflow_mip PUBLIC motionflow_apps_common Eigen3::Eigen)
target_link_libraries(motionflow_mip PRIVATE motionflow_build_options)
