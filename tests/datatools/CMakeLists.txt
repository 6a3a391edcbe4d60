# Command-line tests of the data tools: `motionflow split` (split.sh), and a far-off stamp that
# train and transform --rate refuse instead of resampling without bound (far_stamp.sh), inputs
# without a size (devices, FIFOs) refused at once (bounded_read.sh), outputs never written
# through a planted link or into a device, FIFO or directory (output_files.sh), the CSV rules:
# quoting, field counts, label length, directories and errno texts (csv_rules.sh), `motionflow plan`
# output and its bad arguments (plan_cli.sh).
if(TARGET motionflow)
  foreach(_t split far_stamp bounded_read output_files csv_rules plan_cli)
    add_test(NAME datatools:${_t}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${_t}.sh $<TARGET_FILE:motionflow> ${PROJECT_SOURCE_DIR}/fixtures/demos
                     ${CMAKE_CURRENT_BINARY_DIR}/${_t})
    set_tests_properties(datatools:${_t} PROPERTIES TIMEOUT 120)
  endforeach()
endif()
