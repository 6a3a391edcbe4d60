# The core's own unit tests on the Cortex-M7 (included from toolchains/mcu/CMakeLists.txt; uses
# its mf_mcu_image(), MF_MCU_DATA and MF_MCU_QEMU). docs/building.md, "The Cortex-M7 test runner".
#
#   mf_mcu_core_tests.elf   tests/core/*.cpp - the same sources as the hosted test_core - built
#                           against mcu_catch (tests/support/mcu_catch: a Catch2-compatible subset
#                           whose <catch2/catch.hpp> is on this image's include path only)
#   mf_mcu_stack.elf        stack use of load_model, Recognizer::push, Predictor::predict and
#                           Planner::plan (McuFloat, the linked-in MCU model), measured by painting
#                           (stack_paint.c), with the linker script's default stack
#   mf_mcu_catch_selftest.elf  the runner's own test (a CHECK, a REQUIRE, a REQUIRE in a section fail on purpose)
#
# The test sources build their models with the trainer's writer and preprocessing (apps/train,
# which allocates and throws): mf_mcu_test_support compiles those sources for the M7 with
# exceptions on. The core (motionflow::core) is linked exactly as in the demo image: no
# exceptions, no RTTI, no heap. Only the test code uses the heap (newlib's malloc).

set(MF_MCU_TEST_TIMEOUT 120 CACHE STRING "Seconds before a hung Cortex-M7 test image fails its test")
# The test image's stack: the demo's 32 KiB (the linker script's default). The peak of the test
# code is measured by painting and printed at the end of each run, which fails if it comes within
# 1 KiB of the end (core_tests_stack.c); measured: under 11 KiB.
set(MF_MCU_TEST_STACK 0x8000 CACHE STRING "Stack size of the Cortex-M7 test image (bytes)")

set(_mf_src ${PROJECT_SOURCE_DIR})

# Test-only code for the M7: M_PI and friends (newlib hides them under -std=c++17), exceptions
# on (the trainer's sources throw; an exception that is thrown ends the run: no handler).
add_library(mf_mcu_test_flags INTERFACE)
target_compile_definitions(mf_mcu_test_flags INTERFACE _GNU_SOURCE MF_SOURCE_DIR="${_mf_src}" MF_TEST_SMALL_RAM)
target_compile_options(mf_mcu_test_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-fexceptions>)

# The runner (main) and the Catch2-compatible header.
add_library(mf_mcu_catch STATIC ${_mf_src}/tests/support/mcu_catch/mcu_catch.cpp)
target_include_directories(mf_mcu_catch SYSTEM PUBLIC ${_mf_src}/tests/support/mcu_catch)
target_link_libraries(mf_mcu_catch PRIVATE motionflow_build_options)

# The parts of the trainer the test sources call (model writer, GP fitting, resampling,
# velocity filter, planning sections): the desktop sources, unchanged.
add_library(mf_mcu_test_support STATIC
  ${_mf_src}/apps/train/model_writer.cpp ${_mf_src}/apps/train/preprocess.cpp
  ${_mf_src}/apps/train/planning_train.cpp ${_mf_src}/apps/train/prediction_train.cpp
  ${_mf_src}/apps/train/trainer.cpp ${_mf_src}/apps/train/clustering.cpp ${_mf_src}/apps/common/kmeans.cpp)
target_include_directories(mf_mcu_test_support PUBLIC ${_mf_src}/apps ${_mf_src}/tests)
target_link_libraries(mf_mcu_test_support PUBLIC motionflow::core mf_mcu_test_flags PRIVATE motionflow_build_options)

# newlib-nano's printf prints floating point only with _printf_float linked in.
set(MF_MCU_TEST_LINK -Wl,-u,_printf_float)

file(GLOB MF_MCU_CORE_TEST_SOURCES CONFIGURE_DEPENDS ${_mf_src}/tests/core/*.cpp)
mf_mcu_image(mf_mcu_core_tests ${MF_MCU_CORE_TEST_SOURCES} core_tests_stack.c stack_paint.c)
target_link_libraries(mf_mcu_core_tests PRIVATE mf_mcu_catch mf_mcu_test_support motionflow_build_options)
target_include_directories(mf_mcu_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_options(mf_mcu_core_tests PRIVATE ${MF_MCU_TEST_LINK} -Wl,--defsym=STACK_SIZE=${MF_MCU_TEST_STACK})

mf_mcu_image(mf_mcu_stack stack_use.cpp stack_paint.c)
add_dependencies(mf_mcu_stack mf_mcu_data)
target_include_directories(mf_mcu_stack PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mf_mcu_stack PRIVATE mf_mcu_catch motionflow::core mf_mcu_test_flags motionflow_build_options)
target_link_options(mf_mcu_stack PRIVATE ${MF_MCU_TEST_LINK})

# The runner's own test: three cases fail on purpose.
mf_mcu_image(mf_mcu_catch_selftest ${_mf_src}/tests/support/mcu_catch/selftest.cpp)
target_link_libraries(mf_mcu_catch_selftest PRIVATE mf_mcu_catch motionflow_build_options)
target_link_options(mf_mcu_catch_selftest PRIVATE ${MF_MCU_TEST_LINK})

foreach(_img mf_mcu_core_tests mf_mcu_stack)
  add_custom_command(TARGET ${_img} POST_BUILD COMMAND ${MF_ARM_SIZE} $<TARGET_FILE:${_img}> VERBATIM)
endforeach()

if(MF_QEMU_SYSTEM_ARM)
  # The core tests in MF_MCU_TEST_SHARDS runs of the image (ctest -j runs them side by side);
  # shard i runs the test cases at positions i, i + N, ... (the runner's --shard-* arguments,
  # passed by semihosting). Every case runs in exactly one shard. 15 shards of about 5 cases: the
  # cases' trained models take up to about 3.4 MB of the board's 4 MB of heap and newlib-nano's
  # heap fragments over a run, so longer runs grew it into the stack (found as the painted stack
  # overwritten at 32 and 64 KiB alike, every case passing: 5 shards of 15 failed so after two
  # cases were added); 5-case runs peak well inside it. A qemu start costs about 0.3 s.
  set(MF_MCU_TEST_SHARDS 15 CACHE STRING "Runs the Cortex-M7 core tests are split into")
  math(EXPR _last "${MF_MCU_TEST_SHARDS} - 1")
  foreach(i RANGE ${_last})
    add_test(NAME mcu_core_tests_${i}
      COMMAND ${MF_QEMU_SYSTEM_ARM} -M mps2-an500 -nographic -monitor none -serial none
              -semihosting-config enable=on,target=native,arg=mf_mcu_core_tests,arg=--shard-count,arg=${MF_MCU_TEST_SHARDS},arg=--shard-index,arg=${i}
              -kernel $<TARGET_FILE:mf_mcu_core_tests>)
    set_tests_properties(mcu_core_tests_${i} PROPERTIES TIMEOUT ${MF_MCU_TEST_TIMEOUT})
  endforeach()
  # A failing CHECK, REQUIRE and REQUIRE in a section must make the image exit 1 with this summary (and the
  # other cases of the self-test pass): else a broken runner could pass every test.
  add_test(NAME mcu_catch_selftest
    COMMAND sh -c "out=$(\"$0\" \"$@\" 2>&1); rc=$?; printf '%s\\n' \"$out\"; echo \"qemu exit status: $rc (expected 1)\"; test $rc -eq 1 && printf '%s\\n' \"$out\" | grep -q 'mcu_catch: shard 0 of 1: 7 test cases: 4 passed, 3 failed; 24 assertions: 21 passed, 3 failed' && printf '%s\\n' \"$out\" | grep -q 'with expansion: 1 == 2'"
            ${MF_MCU_QEMU} -kernel $<TARGET_FILE:mf_mcu_catch_selftest>)
  set_tests_properties(mcu_catch_selftest PROPERTIES TIMEOUT ${MF_MCU_QEMU_TIMEOUT})
  add_test(NAME mcu_stack_use COMMAND ${MF_MCU_QEMU} -kernel $<TARGET_FILE:mf_mcu_stack>)
  set_tests_properties(mcu_stack_use PROPERTIES TIMEOUT ${MF_MCU_QEMU_TIMEOUT})
endif()
