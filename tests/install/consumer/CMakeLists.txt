# A downstream project that uses the installed package: find_package(motionflow).
cmake_minimum_required(VERSION 3.20)
project(motionflow_consumer LANGUAGES CXX)
find_package(motionflow 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE motionflow::core)
