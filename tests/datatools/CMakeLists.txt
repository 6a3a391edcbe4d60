# Command-line tests of the data tools (`motionflow split`, far-off stamps in train and transform).
if(TARGET motionflow)
  add_test(NAME datatools:split
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/split.sh $<TARGET_FILE:motionflow> ${PROJECT_SOURCE_DIR}/fixtures/demos
                   ${CMAKE_CURRENT_BINARY_DIR}/split)
  set_tests_properties(datatools:split PROPERTIES TIMEOUT 120)
endif()

# One far-off stamp: train and transform --rate stop with an error instead of unbounded resampling.
if(TARGET motionflow)
  add_test(NAME datatools:far_stamp
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/far_stamp.sh $<TARGET_FILE:motionflow> ${PROJECT_SOURCE_DIR}/fixtures/demos
                   ${CMAKE_CURRENT_BINARY_DIR}/far_stamp)
  set_tests_properties(datatools:far_stamp PROPERTIES TIMEOUT 120)
endif()
