# URDF robot descriptions (host tools only: urdfdom is a host library here).
find_package(urdfdom QUIET)
if(NOT urdfdom_FOUND)
  message(STATUS "urdfdom not found: motionflow_robots (URDF import) not built")
  return()
endif()
set(MF_ROBOTS_DIR ${PROJECT_SOURCE_DIR}/fixtures/robots)
set(MF_ROBOTS_HDR ${CMAKE_CURRENT_BINARY_DIR}/gen/robots_embedded.hpp)
add_custom_command(OUTPUT ${MF_ROBOTS_HDR}
  COMMAND ${CMAKE_COMMAND} -DBAXTER=${MF_ROBOTS_DIR}/baxter_right_arm.urdf -DMX=${MF_ROBOTS_DIR}/manipulator_x_7dof.urdf
          -DOUT=${MF_ROBOTS_HDR} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${MF_ROBOTS_DIR}/baxter_right_arm.urdf ${MF_ROBOTS_DIR}/manipulator_x_7dof.urdf embed.cmake)
add_library(motionflow_robots STATIC robots.cpp ${MF_ROBOTS_HDR})
target_include_directories(motionflow_robots PUBLIC ${PROJECT_SOURCE_DIR}/apps PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(motionflow_robots PUBLIC motionflow_train PRIVATE urdfdom::urdfdom_model)
target_link_libraries(motionflow_robots PRIVATE motionflow_build_options)
