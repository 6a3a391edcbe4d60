# Cross toolchain: bare-metal Arm Cortex-M7 with double-precision FPU (Debian's gcc-arm-none-eabi
# + newlib). Builds the core and the MCU image (toolchains/mcu/); the top-level CMakeLists sees
# CMAKE_SYSTEM_NAME Generic, sets MF_BARE_METAL and skips port/, apps/ and tests/.
#
#   cmake -S . -B build-mcu -G Ninja -DCMAKE_TOOLCHAIN_FILE=toolchains/cortex-m7.cmake   (or: cmake --preset mcu)
#
# Code generation: -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb (multilib
# thumb/v7e-m+dp/hard), no exceptions, no RTTI, one section per function/object and
# --gc-sections so only what is called is linked. newlib-nano (--specs=nano.specs) on compile
# and link lines (it selects nano's newlib.h). The system-call layer is chosen by the image:
# toolchains/mcu links librdimon (semihosting, --specs=rdimon.specs) for qemu.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No OS to link a test executable against while probing the compiler.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(MF_MCU_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
set(MF_MCU_COMMON_FLAGS "${MF_MCU_CPU_FLAGS} -ffunction-sections -fdata-sections --specs=nano.specs")
set(CMAKE_C_FLAGS_INIT "${MF_MCU_COMMON_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${MF_MCU_COMMON_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${MF_MCU_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,--gc-sections")
# Release: size and speed both matter on an MCU; -O2 avoids -O3's code growth.
set(CMAKE_C_FLAGS_RELEASE_INIT "-O2 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELEASE_INIT "-O2 -DNDEBUG")

set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Eigen is header-only; its config points at /usr/include/eigen3 (nothing but Eigen there).
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3 (header-only, from the host)")
