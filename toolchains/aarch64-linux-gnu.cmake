# Cross toolchain: Linux on 64-bit ARM (aarch64), Debian's g++-aarch64-linux-gnu.
#
#   cmake -S . -B build-aarch64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-linux-gnu.cmake \
#         -DMF_BUILD_APPS=OFF -DMF_BUILD_DDS=OFF      (or: cmake --preset aarch64)
#
# Tests run through qemu-user (binfmt is not mounted here, so the emulator is explicit):
# ctest and catch_discover_tests prefix every test command with CMAKE_CROSSCOMPILING_EMULATOR.
# Header-only host packages (Eigen, Catch2) are used from the host; nothing else from the host
# is searched (find_* look only under the cross sysroot).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(MF_CROSS_TRIPLE aarch64-linux-gnu)
set(MF_CROSS_QEMU qemu-aarch64)
set(MF_CROSS_EXTRA_FLAGS "")

include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
