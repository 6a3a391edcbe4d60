# Shared part of the Linux cross toolchain files (aarch64-linux-gnu.cmake, arm-linux-gnueabihf.cmake):
# they set CMAKE_SYSTEM_PROCESSOR, MF_CROSS_TRIPLE, MF_CROSS_QEMU and MF_CROSS_EXTRA_FLAGS, then
# include this file.
set(MF_CROSS_SYSROOT /usr/${MF_CROSS_TRIPLE})
set(CMAKE_C_COMPILER ${MF_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${MF_CROSS_TRIPLE}-g++)
set(CMAKE_C_FLAGS_INIT "${MF_CROSS_EXTRA_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${MF_CROSS_EXTRA_FLAGS}")

set(CMAKE_FIND_ROOT_PATH ${MF_CROSS_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# -L: where qemu finds the target's ld.so and libc. -E LD_LIBRARY_PATH: the guest's loader must
# not pick up host x86-64 libraries (and multi-threaded programs hang without it).
set(CMAKE_CROSSCOMPILING_EMULATOR ${MF_CROSS_QEMU} -L ${MF_CROSS_SYSROOT} -E LD_LIBRARY_PATH=${MF_CROSS_SYSROOT}/lib)

# Eigen: its config points at /usr/include/eigen3, which holds nothing but Eigen.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3 (header-only, from the host)")

# Catch2: its config points at /usr/include, and -isystem /usr/include would let the host's
# glibc/libstdc++ headers shadow the cross ones. Stage a private prefix whose include/ holds
# only catch2/ (symlinked) and whose lib/cmake/Catch2 links the host config files; the config
# computes its prefix from its own location, so the target's include dir is <stage>/include.
# Catch2Targets-none.cmake is left out: it only locates the host's x86-64 libCatch2WithMain.a,
# which a cross build must not link (tests/ has its own test main).
get_property(_mf_in_try_compile GLOBAL PROPERTY IN_TRY_COMPILE)
if(NOT _mf_in_try_compile AND EXISTS /usr/lib/cmake/Catch2/Catch2Config.cmake)
  set(_mf_stage ${CMAKE_BINARY_DIR}/_host_headers)
  if(NOT EXISTS ${_mf_stage}/include/catch2)
    file(MAKE_DIRECTORY ${_mf_stage}/include ${_mf_stage}/lib/cmake/Catch2)
    file(CREATE_LINK /usr/include/catch2 ${_mf_stage}/include/catch2 SYMBOLIC)
    file(GLOB _mf_catch_cfg /usr/lib/cmake/Catch2/*.cmake)
    foreach(f ${_mf_catch_cfg})
      get_filename_component(n ${f} NAME)
      if(NOT n MATCHES "^Catch2Targets-")
        file(CREATE_LINK ${f} ${_mf_stage}/lib/cmake/Catch2/${n} SYMBOLIC)
      endif()
    endforeach()
  endif()
  set(Catch2_DIR ${_mf_stage}/lib/cmake/Catch2 CACHE PATH "Catch2 v2 (header-only, host headers staged)")
endif()
