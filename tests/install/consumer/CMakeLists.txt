# A downstream project that uses the installed package: find_package(motionflow).
#   consumer        main.cpp, motionflow::core alone
#   readme_example  the README's example program (MF_README_EXAMPLE: the file install_consumer.sh
#                   cut out of README.md), motionflow::port (and through it motionflow::core, Eigen)
cmake_minimum_required(VERSION 3.20)
project(motionflow_consumer LANGUAGES CXX)
find_package(motionflow 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE motionflow::core)
if(NOT MF_README_EXAMPLE)
  message(FATAL_ERROR "MF_README_EXAMPLE (the README's example program) is not set")
endif()
add_executable(readme_example ${MF_README_EXAMPLE})
target_link_libraries(readme_example PRIVATE motionflow::port)
