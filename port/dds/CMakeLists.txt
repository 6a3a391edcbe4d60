# motionflow::dds - Cyclone DDS transport: ROS 2-compatible message types (idlc), a small RAII
# C++ layer over the C API, converters, loopback configuration. Used by port/ and apps/ only.
if(NOT MF_BUILD_DDS)
  return()
endif()

find_package(CycloneDDS REQUIRED)

# ---- message types: idlc -> C (final extensibility = XCDR1, what ROS 2 over Cyclone uses) ----
set(MF_DDS_IDL
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/builtin_interfaces.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/std_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/geometry_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/trajectory_msgs.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/idl/motionflow_msgs.idl)
idlc_generate(TARGET motionflow_dds_idl
  FILES ${MF_DDS_IDL}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl
  DEFAULT_EXTENSIBILITY final)
# idlc_generate makes an INTERFACE library carrying the generated sources. Compile them into
# motionflow_dds exactly once (not into every target that links it).
get_target_property(MF_DDS_IDL_SOURCES motionflow_dds_idl INTERFACE_SOURCES)

file(GLOB MF_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(motionflow_dds STATIC ${MF_DDS_SOURCES} ${MF_DDS_IDL_SOURCES})
add_library(motionflow::dds ALIAS motionflow_dds)
add_dependencies(motionflow_dds motionflow_dds_idl_generate)
set_target_properties(motionflow_dds PROPERTIES OUTPUT_NAME motionflow_dds EXPORT_NAME dds)
target_include_directories(motionflow_dds PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR})  # the idlc-generated headers
target_link_libraries(motionflow_dds PUBLIC CycloneDDS::ddsc PRIVATE motionflow::port)
target_compile_features(motionflow_dds PUBLIC cxx_std_17)
# DDS Security (security.cpp): the plugins of the Cyclone DDS found, by absolute path (Debian
# keeps them outside the loader's search path, in libddsc0debian/).
if(TARGET CycloneDDS::dds_security_auth AND TARGET CycloneDDS::dds_security_ac AND TARGET CycloneDDS::dds_security_crypto)
  target_compile_definitions(motionflow_dds PRIVATE
    MF_DDS_SECURITY_AUTH_LIB="$<TARGET_FILE:CycloneDDS::dds_security_auth>"
    MF_DDS_SECURITY_AC_LIB="$<TARGET_FILE:CycloneDDS::dds_security_ac>"
    MF_DDS_SECURITY_CRYPTO_LIB="$<TARGET_FILE:CycloneDDS::dds_security_crypto>")
  set(MF_DDS_HAS_SECURITY ON CACHE INTERNAL "")
  # The identity certificate and its private key are checked against each other before DDS
  # starts, with the OpenSSL the security plugins use (security.cpp).
  find_package(OpenSSL REQUIRED COMPONENTS Crypto)
  target_link_libraries(motionflow_dds PRIVATE OpenSSL::Crypto)
  target_compile_definitions(motionflow_dds PRIVATE MF_DDS_HAS_OPENSSL=1)
else()
  set(MF_DDS_HAS_SECURITY OFF CACHE INTERNAL "")
endif()
# Strict warnings on our C++; the idlc-generated C is compiled as it comes (the target's
# warnings are for C++ sources only).
target_link_libraries(motionflow_dds PRIVATE motionflow_build_options)

# Loopback-only configuration for tests and single-machine runs (CYCLONEDDS_URI=file://...).
set(MF_DDS_LOOPBACK_XML ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds-loopback.xml CACHE INTERNAL "")

# ---- round-trip latency benchmark (two processes over loopback) ------------------------------
add_executable(mf_dds_pingpong bench/pingpong.cpp)
target_link_libraries(mf_dds_pingpong PRIVATE motionflow::dds)
target_link_libraries(mf_dds_pingpong PRIVATE motionflow_build_options)
