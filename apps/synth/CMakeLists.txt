# Synthetic interacting demonstrations: the generator library (mf_synth, used by tests and
# evaluation) and the `motionflow synth` subcommand (mf_cmd_synth). docs/synth.md.
add_library(mf_synth STATIC synth.cpp families.cpp)
target_include_directories(mf_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mf_synth PUBLIC motionflow_apps_common Eigen3::Eigen)
target_link_libraries(mf_synth PRIVATE motionflow_build_options)
# Same seed, same bits on every platform: no FMA contraction in the generator.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(mf_synth PRIVATE -ffp-contract=off)
endif()

if(MF_BUILD_APPS)
  add_library(mf_cmd_synth STATIC synth_cmd.cpp)
  target_link_libraries(mf_cmd_synth PUBLIC mf_synth motionflow_apps_common CLI11::CLI11)
  target_link_libraries(mf_cmd_synth PRIVATE motionflow_build_options)
endif()
