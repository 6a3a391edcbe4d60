# libFuzzer targets (docs/fixtures.md, "Fuzzing"); only with -DMF_BUILD_FUZZ=ON and clang.
#   fuzz_model_load  arbitrary bytes -> mf::load_model<Cfg> for SbcDouble, SbcFloat, McuFloat,
#                    FuzzFloat, FuzzDouble; a model that validates must run a Recognizer and a
#                    Planner with finite outputs (model_exercise.hpp)
#   fuzz_model_patch small edits (header, table, any section) of full-size base models read once
#                    (MF_FUZZ_BASE_MODELS), CRC kept valid incrementally; same checks
#   fuzz_csv         arbitrary text -> parse_demos_csv: returns a well-formed set or throws DataError
# toolchains/tests.d/50-fuzz.sh builds and runs them (build-fuzz/, seeds made at run time: fuzzing
# preset models by the trainer, pieces of fixtures/); dictionaries: model.dict, csv.dict. It configures with -DMF_SANITIZE=ON and -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link so
# the libraries under test (core, CSV reader) carry ASan/UBSan and coverage instrumentation too.
# Self-contained (no Catch2, no mf_add_test): the top level adds it directly when tests are off.
if(NOT MF_BUILD_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "motionflow: MF_BUILD_FUZZ needs clang (libFuzzer); ${CMAKE_CXX_COMPILER_ID} found: no fuzz targets")
  return()
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(STATUS "motionflow: fuzz targets without -fsanitize=fuzzer-no-link in CMAKE_CXX_FLAGS: the libraries are not coverage-instrumented")
endif()

set(MF_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
function(mf_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_libraries(${name} PRIVATE motionflow_build_options)
  target_compile_options(${name} PRIVATE ${MF_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${MF_FUZZ_FLAGS})
endfunction()

mf_add_fuzzer(fuzz_model_load motionflow::core)
mf_add_fuzzer(fuzz_model_patch motionflow::core)
mf_add_fuzzer(fuzz_csv motionflow_apps_common)
