# Tests of motionflow::dds. They really go over Cyclone DDS, on loopback only: each test case
# uses its own domain id (test_dds_local 101-119, test_dds_wire 121-139, test_dds_alloc
# 141-149, test_dds_ros2 161-164, test_dds_security 171-179) and forces the loopback configuration in code; ctest
# additionally sets CYCLONEDDS_URI to port/dds/cyclonedds-loopback.xml for every test process.
if(NOT MF_BUILD_DDS OR NOT TARGET motionflow_dds)
  return()
endif()

set(MF_DDS_TEST_ENV "CYCLONEDDS_URI=file://${MF_DDS_LOOPBACK_XML}")

# The other process of the wire tests.
add_executable(mf_dds_test_peer peer.cpp)
target_link_libraries(mf_dds_test_peer PRIVATE motionflow::dds)
target_link_libraries(mf_dds_test_peer PRIVATE motionflow_build_options)

# Like mf_add_test, plus the loopback environment and a time limit per test case.
function(mf_add_dds_test name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE mf_test_main motionflow::dds ${A_LIBS})
  target_link_libraries(${name} PRIVATE motionflow_build_options)
  target_compile_definitions(${name} PRIVATE MF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}:" DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "${MF_DDS_TEST_ENV}" TIMEOUT 120 LABELS dds)
endfunction()

mf_add_dds_test(test_dds_local SOURCES test_dds_local.cpp)
mf_add_dds_test(test_dds_wire SOURCES test_dds_wire.cpp LIBS motionflow::port)
target_compile_definitions(test_dds_wire PRIVATE MF_DDS_TEST_PEER="$<TARGET_FILE:mf_dds_test_peer>")
add_dependencies(test_dds_wire mf_dds_test_peer)
# The malloc interposer must not meet ASan's.
if(NOT MF_SANITIZE)
  mf_add_dds_test(test_dds_alloc SOURCES test_dds_alloc.cpp ${PROJECT_SOURCE_DIR}/tests/alloc/alloc_counter.cpp)
  target_include_directories(test_dds_alloc PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(test_dds_alloc PRIVATE Eigen3::Eigen)
endif()

# ---- matching against IDL written from the official ROS 2 .msg files (issue 14) ------------
# tests/dds/ros2_idl/ holds <pkg>/msg/<Msg>_.idl as rosidl_generator_dds_idl writes them (member
# names with a trailing underscore). idlc compiles them twice: with type information (its
# default) and without (-t), each into a peer program that uses only Cyclone's C API. The
# peers cannot link motionflow::dds: the generated symbols have the same names as ours.
find_package(CycloneDDS REQUIRED)  # its imported targets are local to port/dds
find_program(MF_IDLC idlc REQUIRED)
set(MF_ROS2_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ros2_idl)
set(MF_ROS2_IDL
  builtin_interfaces/msg/Time_ builtin_interfaces/msg/Duration_ std_msgs/msg/Header_
  geometry_msgs/msg/Point_ geometry_msgs/msg/PointStamped_
  trajectory_msgs/msg/JointTrajectoryPoint_ trajectory_msgs/msg/JointTrajectory_)
function(mf_ros2_idl_peer name)  # [NO_TYPE_INFO]
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${name}_idl)
  set(flags -x final)  # what idlc does by default too; said explicitly
  if(ARGV1 STREQUAL "NO_TYPE_INFO")
    list(APPEND flags -t)
  endif()
  set(sources "")
  set(all_idl "")
  foreach(f ${MF_ROS2_IDL})
    list(APPEND all_idl ${MF_ROS2_IDL_DIR}/${f}.idl)
  endforeach()
  foreach(f ${MF_ROS2_IDL})
    add_custom_command(OUTPUT ${out}/${f}.c ${out}/${f}.h
      COMMAND ${MF_IDLC} ${flags} -I ${MF_ROS2_IDL_DIR} -b ${MF_ROS2_IDL_DIR} -o ${out} ${MF_ROS2_IDL_DIR}/${f}.idl
      DEPENDS ${all_idl}
      COMMENT "idlc ${flags} ros2_idl/${f}.idl"
      VERBATIM)
    list(APPEND sources ${out}/${f}.c)
  endforeach()
  add_executable(${name} ros2_peer.cpp ${sources})
  target_include_directories(${name} PRIVATE ${out})
  target_link_libraries(${name} PRIVATE CycloneDDS::ddsc)
  target_link_libraries(${name} PRIVATE motionflow_build_options)
endfunction()
mf_ros2_idl_peer(mf_dds_ros2_peer)
mf_ros2_idl_peer(mf_dds_ros2_peer_no_typeinfo NO_TYPE_INFO)

# Domain ids 161-164.
mf_add_dds_test(test_dds_ros2 SOURCES test_dds_ros2.cpp)
target_compile_definitions(test_dds_ros2 PRIVATE MF_DDS_ROS2_PEER="$<TARGET_FILE:mf_dds_ros2_peer>"
  MF_DDS_ROS2_PEER_NO_TYPEINFO="$<TARGET_FILE:mf_dds_ros2_peer_no_typeinfo>")
add_dependencies(test_dds_ros2 mf_dds_ros2_peer mf_dds_ros2_peer_no_typeinfo)

# ---- DDS Security (the secure profile): domain ids 171-179 ---------------------------------
# Certificates from toolchains/make-security.sh into the build dir; the encryption case captures
# lo with an AF_PACKET socket (root or CAP_NET_RAW, as in CI) and fails, saying so, otherwise.
if(MF_DDS_HAS_SECURITY)
  # The certificates, made once per ctest run before any case needs them (a fixture: cases run
  # in parallel); run by hand, the test makes them itself when they are missing.
  add_test(NAME test_dds_security_certs
    COMMAND bash ${PROJECT_SOURCE_DIR}/toolchains/make-security.sh ${CMAKE_CURRENT_BINARY_DIR}/security)
  set_tests_properties(test_dds_security_certs PROPERTIES FIXTURES_SETUP mf_dds_security LABELS dds TIMEOUT 60)
  add_executable(test_dds_security test_dds_security.cpp)
  target_link_libraries(test_dds_security PRIVATE mf_test_main motionflow::dds)
  target_link_libraries(test_dds_security PRIVATE motionflow_build_options)
  target_compile_definitions(test_dds_security PRIVATE MF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MF_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}" MF_DDS_TEST_PEER="$<TARGET_FILE:mf_dds_test_peer>")
  add_dependencies(test_dds_security mf_dds_test_peer)
  catch_discover_tests(test_dds_security TEST_PREFIX "test_dds_security:" DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "${MF_DDS_TEST_ENV}" TIMEOUT 120 LABELS dds FIXTURES_REQUIRED mf_dds_security)
endif()
