# Robustness: the tools on recorded-like data in another frame, rate and length (needs the CLI).
if(TARGET motionflow)
  add_test(NAME robustness:foreign_data
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/foreign_data.sh $<TARGET_FILE:motionflow> ${CMAKE_CURRENT_BINARY_DIR}/foreign)
  set_tests_properties(robustness:foreign_data PROPERTIES TIMEOUT 600 LABELS robustness)
endif()
