# Generator tests (library) and command-line tests of `motionflow synth`.
if(NOT TARGET mf_synth)
  return()
endif()
mf_add_test(test_synth SOURCES test_synth.cpp LIBS mf_synth)
mf_add_test(test_families SOURCES test_families.cpp LIBS mf_synth mf_describe)

if(TARGET motionflow)
  set(_mf $<TARGET_FILE:motionflow>)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
  # Runs CMD ARGS; passes when it exits non-zero and its stderr contains EXPECT.
  set(_expect ${CMAKE_CURRENT_BINARY_DIR}/expect_error.cmake)
  file(WRITE ${_expect} [=[
execute_process(COMMAND ${CMD} ${ARGS} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit, got 0; stdout: ${out}")
endif()
string(FIND "${err}" "${EXPECT}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "stderr does not mention '${EXPECT}': ${err}")
endif()
message(STATUS "exit ${rc}: ${err}")
]=])
  add_test(NAME synth_cli:help COMMAND ${_mf} synth --help)
  set_tests_properties(synth_cli:help PROPERTIES PASS_REGULAR_EXPRESSION "--per-mode.*--seed.*--test-fraction")
  # Regenerate the fixtures through the command line, then compare byte for byte.
  add_test(NAME synth_cli:generate COMMAND ${_mf} synth -o ${_out} --seed 1 --out-all ${_out}/all.csv)
  set_tests_properties(synth_cli:generate PROPERTIES FIXTURES_SETUP synth_cli_out)
  foreach(f train test)
    add_test(NAME synth_cli:fixture_${f} COMMAND ${CMAKE_COMMAND} -E compare_files ${_out}/${f}.csv
             ${PROJECT_SOURCE_DIR}/fixtures/demos/${f}.csv)
    set_tests_properties(synth_cli:fixture_${f} PROPERTIES FIXTURES_REQUIRED synth_cli_out)
  endforeach()
  # Families: regenerate each bundled split with its documented command and compare byte for byte.
  add_test(NAME synth_cli:family_list COMMAND ${_mf} synth --family list)
  set_tests_properties(synth_cli:family_list PROPERTIES PASS_REGULAR_EXPRESSION
                       "interaction.*handover.*cooperation.*writing.*many.*handover_region")
  foreach(fam interaction handover cooperation writing many handover_region)
    add_test(NAME synth_cli:family_${fam}_generate COMMAND ${_mf} synth --family ${fam} -o ${_out}/families/${fam} --seed 1)
    set_tests_properties(synth_cli:family_${fam}_generate PROPERTIES FIXTURES_SETUP synth_family_${fam})
    foreach(f train test)
      add_test(NAME synth_cli:family_${fam}_${f} COMMAND ${CMAKE_COMMAND} -E compare_files ${_out}/families/${fam}/${f}.csv
               ${PROJECT_SOURCE_DIR}/fixtures/families/${fam}/${f}.csv)
      set_tests_properties(synth_cli:family_${fam}_${f} PROPERTIES FIXTURES_REQUIRED synth_family_${fam})
    endforeach()
  endforeach()
  add_test(NAME synth_cli:bad_family_msg COMMAND ${CMAKE_COMMAND} -DCMD=${_mf} "-DARGS=synth;-o;${_out}/bad;--family;nope"
           -DEXPECT=--family -P ${_expect})
  add_test(NAME synth_cli:bad_family_rate_msg COMMAND ${CMAKE_COMMAND} -DCMD=${_mf}
           "-DARGS=synth;-o;${_out}/bad;--family;handover;--rate;0" -DEXPECT=--rate -P ${_expect})
  # Bad arguments: non-zero exit and a message naming the problem.
  foreach(case "rate;--rate;0" "rate_neg;--rate;-1" "per_mode;--per-mode;0" "fraction;--test-fraction;2"
          "fraction_empty;--test-fraction;0")
    list(GET case 0 name)
    list(GET case 1 opt)
    list(GET case 2 val)
    add_test(NAME synth_cli:bad_${name} COMMAND ${_mf} synth -o ${_out}/bad ${opt} ${val})
    set_tests_properties(synth_cli:bad_${name} PROPERTIES WILL_FAIL TRUE)
    add_test(NAME synth_cli:bad_${name}_msg COMMAND ${CMAKE_COMMAND} -DCMD=${_mf} "-DARGS=synth;-o;${_out}/bad;${opt};${val}"
             -DEXPECT=${opt} -P ${_expect})
  endforeach()
  add_test(NAME synth_cli:no_output COMMAND ${_mf} synth)
  set_tests_properties(synth_cli:no_output PROPERTIES WILL_FAIL TRUE)
  # A directory below a regular file cannot be created.
  add_test(NAME synth_cli:unwritable COMMAND ${_mf} synth -o ${PROJECT_SOURCE_DIR}/CMakeLists.txt/sub)
  set_tests_properties(synth_cli:unwritable PROPERTIES WILL_FAIL TRUE)
endif()
