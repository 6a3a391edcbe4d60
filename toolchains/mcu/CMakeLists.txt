# Cortex-M7 image for QEMU's mps2-an500 board (configured with toolchains/cortex-m7.cmake).
#
#   mf_mcu_demo.elf             startup.c + mcu_main.cpp + motionflow::core, semihosting stdio
#   mf_mcu_exit_status_check.elf   exits 3 on purpose (guards the test harness, see below)
#   mf_mcu_bench.elf            bench_main.cpp: instruction counts of mf_mcu_demo's workload (run under -icount)
#   mf_mcu_core_tests.elf, mf_mcu_stack.elf   the core's unit tests and the stack figures
#                               (core_tests.cmake, included at the end)
#
# Tests (ctest in the build dir):
#   mcu_demo                    runs mf_mcu_demo.elf under qemu-system-arm; passes on exit 0
#   mcu_exit_status_propagates  passes only if QEMU exits with exactly the image's status 3
#   mcu_bench                   runs mf_mcu_bench.elf twice, prints its figures; fails on a failed run or check
#                               (statuses, calibration) or if the two outputs differ
#   mcu_core_tests, mcu_stack_use   see core_tests.cmake
if(NOT MF_BARE_METAL)
  message(FATAL_ERROR "toolchains/mcu is only for the bare-metal (Cortex-M7) build")
endif()

set(MF_MCU_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
set(MF_MCU_QEMU_TIMEOUT 60 CACHE STRING "Seconds before a hung QEMU run fails its test")

# Reset handler + vector table; shared by both images.
add_library(mf_mcu_startup OBJECT startup.c)
target_compile_options(mf_mcu_startup PRIVATE -Wall -Wextra)

# Semihosting (librdimon) instead of nosys stubs; our own startup instead of rdimon-crt0.
function(mf_mcu_image name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:mf_mcu_startup>)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${MF_MCU_LINKER_SCRIPT})
  target_link_options(${name} PRIVATE
    --specs=rdimon.specs -nostartfiles
    -T${MF_MCU_LINKER_SCRIPT}
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map
    -Wl,--print-memory-usage)
endfunction()

# The model, the test demos and the model's hosted goldens linked into the image (generated from
# fixtures/: the Manipulator-X MCU model, the customer's robot).
set(MF_MCU_MODEL_NAME manipulator-x-mcu-float)
set(MF_MCU_MODEL ${PROJECT_SOURCE_DIR}/fixtures/models/${MF_MCU_MODEL_NAME}.mfm)
set(MF_MCU_DEMOS ${PROJECT_SOURCE_DIR}/fixtures/demos/test.csv)
set(MF_MCU_RECOGNITION ${PROJECT_SOURCE_DIR}/fixtures/golden/${MF_MCU_MODEL_NAME}-recognition.csv)
set(MF_MCU_PLANS ${PROJECT_SOURCE_DIR}/fixtures/golden/${MF_MCU_MODEL_NAME}-plans.csv)
set(MF_MCU_PLANS_W1 ${PROJECT_SOURCE_DIR}/fixtures/golden/${MF_MCU_MODEL_NAME}-plans-w1.csv)
set(MF_MCU_DATA ${CMAKE_CURRENT_BINARY_DIR}/gen/mcu_data.hpp)
add_custom_command(OUTPUT ${MF_MCU_DATA}
  COMMAND ${CMAKE_COMMAND} -DMODEL=${MF_MCU_MODEL} -DDEMOS=${MF_MCU_DEMOS} -DRECOGNITION=${MF_MCU_RECOGNITION}
          -DPLANS=${MF_MCU_PLANS} -DPLANS_W1=${MF_MCU_PLANS_W1} -DOUT=${MF_MCU_DATA} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_data.cmake
  DEPENDS ${MF_MCU_MODEL} ${MF_MCU_DEMOS} ${MF_MCU_RECOGNITION} ${MF_MCU_PLANS} ${MF_MCU_PLANS_W1}
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_data.cmake)
add_custom_target(mf_mcu_data DEPENDS ${MF_MCU_DATA})

mf_mcu_image(mf_mcu_demo mcu_main.cpp)
add_dependencies(mf_mcu_demo mf_mcu_data)
target_include_directories(mf_mcu_demo PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(mf_mcu_demo PRIVATE motionflow::core)
target_link_libraries(mf_mcu_demo PRIVATE motionflow_build_options)

mf_mcu_image(mf_mcu_exit_status_check exit_status_check.c)

# The benchmark: instruction counts of mf_mcu_demo's workload (bench_main.cpp), run under -icount.
mf_mcu_image(mf_mcu_bench bench_main.cpp)
add_dependencies(mf_mcu_bench mf_mcu_data)
target_include_directories(mf_mcu_bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mf_mcu_bench PRIVATE motionflow::core motionflow_build_options)

# Image size (Berkeley format: text = code + rodata + vectors, data, bss) after every link.
get_filename_component(_mf_cc_dir ${CMAKE_CXX_COMPILER} DIRECTORY)
find_program(MF_ARM_SIZE NAMES arm-none-eabi-size HINTS ${_mf_cc_dir} REQUIRED)
add_custom_command(TARGET mf_mcu_demo POST_BUILD
  COMMAND ${MF_ARM_SIZE} $<TARGET_FILE:mf_mcu_demo>
  VERBATIM)

# ---- tests under qemu-system-arm -------------------------------------------------------------
find_program(MF_QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT MF_QEMU_SYSTEM_ARM)
  message(WARNING "qemu-system-arm not found: the Cortex-M7 image is built but not run (install it with toolchains/setup.sh)")
  return()
endif()

# (The top-level CMakeLists calls enable_testing() before adding this directory.)
set(MF_MCU_QEMU ${MF_QEMU_SYSTEM_ARM} -M mps2-an500 -nographic -monitor none -serial none
    -semihosting-config enable=on,target=native)

add_test(NAME mcu_demo COMMAND ${MF_MCU_QEMU} -kernel $<TARGET_FILE:mf_mcu_demo>)
# Pass/fail is the exit status alone (a PASS_REGULAR_EXPRESSION would make ctest ignore it).
set_tests_properties(mcu_demo PROPERTIES TIMEOUT ${MF_MCU_QEMU_TIMEOUT})

add_test(NAME mcu_exit_status_propagates
  COMMAND sh -c "\"$0\" \"$@\"; rc=$?; echo \"qemu exit status: $rc (expected 3)\"; test $rc -eq 3"
          ${MF_MCU_QEMU} -kernel $<TARGET_FILE:mf_mcu_exit_status_check>)
set_tests_properties(mcu_exit_status_propagates PROPERTIES TIMEOUT ${MF_MCU_QEMU_TIMEOUT})

# Instruction counts (figures, not pass/fail on them): QEMU's virtual clock at 2^7 ns per guest
# instruction, read through the FPGAIO counter (bench_main.cpp). Runs the image twice and fails if
# it fails (a wrong status, an inexact calibration) or if the two outputs differ (counts not
# repeatable); prints the first run's output.
add_test(NAME mcu_bench
  COMMAND sh -c "a=$(\"$0\" \"$@\" 2>&1); ra=$?; b=$(\"$0\" \"$@\" 2>&1); rb=$?; printf '%s\\n' \"$a\"; echo \"qemu exit status: $ra, $rb\"; test $ra -eq 0 && test $rb -eq 0 || exit 1; if [ \"$a\" = \"$b\" ]; then echo 'second run: identical output'; else echo 'second run differs:'; printf '%s\\n' \"$b\"; exit 1; fi"
          ${MF_MCU_QEMU} -icount shift=7 -kernel $<TARGET_FILE:mf_mcu_bench>)
set_tests_properties(mcu_bench PROPERTIES TIMEOUT ${MF_MCU_QEMU_TIMEOUT})

# The core's unit tests and the stack figures on the M7 (images mf_mcu_core_tests, mf_mcu_stack).
include(${CMAKE_CURRENT_SOURCE_DIR}/core_tests.cmake)
