# `motionflow describe`: the figures (Catch2, on hand-made demos) and the command on generated files.
if(NOT TARGET mf_describe)
  return()
endif()
mf_add_test(test_describe SOURCES test_describe.cpp LIBS mf_describe)

if(TARGET motionflow)
  set(_mf $<TARGET_FILE:motionflow>)
  # The default fixtures: what the generator put in (40 demos, 4 labels, 10 Hz, rests at both ends).
  add_test(NAME describe_cli:fixtures COMMAND ${_mf} describe ${PROJECT_SOURCE_DIR}/fixtures/demos/train.csv)
  set_tests_properties(describe_cli:fixtures PROPERTIES PASS_REGULAR_EXPRESSION
                       "40 demos, 4 labels;.*rate Hz 10/10/10.*jump > 3 m/s: 0 %.*starting at rest 9[0-9] %, ending at rest 100 %")
  # A generated file: 6 hand-overs a mode at 30 Hz (--csv); the generator's counts and rate.
  add_test(NAME describe_cli:generate COMMAND ${_mf} synth --family handover --per-mode 6 --out-all ${CMAKE_CURRENT_BINARY_DIR}/handover.csv)
  set_tests_properties(describe_cli:generate PROPERTIES FIXTURES_SETUP describe_out)
  add_test(NAME describe_cli:generated_csv COMMAND ${_mf} describe ${CMAKE_CURRENT_BINARY_DIR}/handover.csv --csv)
  set_tests_properties(describe_cli:generated_csv PROPERTIES FIXTURES_REQUIRED describe_out PASS_REGULAR_EXPRESSION
                       "figure,value\ndemos,24\nlabels,4\n.*rate_hz_p90,30\n.*coupling_values,12")
  # Writing: the partner is the same hand in another frame, so every coupling value is 1.
  add_test(NAME describe_cli:writing COMMAND ${_mf} describe ${PROJECT_SOURCE_DIR}/fixtures/families/writing/train.csv)
  set_tests_properties(describe_cli:writing PROPERTIES PASS_REGULAR_EXPRESSION
                       "64 demos, 8 labels;.*rate Hz 40/40/40.*farthest points per axis: 1/1/1")
  # Bad files: a non-zero exit and a message naming the file (and line).
  add_test(NAME describe_cli:missing COMMAND ${_mf} describe ${CMAKE_CURRENT_BINARY_DIR}/no-such-file.csv)
  set_tests_properties(describe_cli:missing PROPERTIES WILL_FAIL TRUE)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad.csv "demo,t,hx,hy,hz\nd1,0,0,0,0\nd1,0.1,abc,0,0\n")
  add_test(NAME describe_cli:bad_value COMMAND ${_mf} describe ${CMAKE_CURRENT_BINARY_DIR}/bad.csv)
  set_tests_properties(describe_cli:bad_value PROPERTIES PASS_REGULAR_EXPRESSION "bad.csv:3:.*'hx' is 'abc'")
  add_test(NAME describe_cli:bad_value_exit COMMAND ${_mf} describe ${CMAKE_CURRENT_BINARY_DIR}/bad.csv)
  set_tests_properties(describe_cli:bad_value_exit PROPERTIES WILL_FAIL TRUE)
endif()
