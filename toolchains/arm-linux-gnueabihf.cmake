# Cross toolchain: Linux on 32-bit ARM hard-float (armhf, ARMv7), Debian's g++-arm-linux-gnueabihf.
#
#   cmake -S . -B build-armhf -G Ninja -DCMAKE_TOOLCHAIN_FILE=toolchains/arm-linux-gnueabihf.cmake \
#         -DMF_BUILD_APPS=OFF -DMF_BUILD_DDS=OFF      (or: cmake --preset armhf)
#
# Tests run through qemu-user (binfmt is not mounted here, so the emulator is explicit):
# ctest and catch_discover_tests prefix every test command with CMAKE_CROSSCOMPILING_EMULATOR.
# Header-only host packages (Eigen, Catch2) are used from the host; nothing else from the host
# is searched (find_* look only under the cross sysroot).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(MF_CROSS_TRIPLE arm-linux-gnueabihf)
set(MF_CROSS_QEMU qemu-arm)
# -Wno-psabi: GCC notes that the ABI for passing some aggregates changed in GCC 7.1 (noise).
set(MF_CROSS_EXTRA_FLAGS "-Wno-psabi")

include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
