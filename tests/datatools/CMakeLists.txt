# Command-line tests of the data tools (`motionflow split`).
if(TARGET motionflow)
  add_test(NAME datatools:split
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/split.sh $<TARGET_FILE:motionflow> ${PROJECT_SOURCE_DIR}/fixtures/demos
                   ${CMAKE_CURRENT_BINARY_DIR}/split)
  set_tests_properties(datatools:split PROPERTIES TIMEOUT 120)
endif()
