# Docs that a test can hold to the code (docs/README checks, label docs).
# readme_cell: README.md's node/record/replay block, run as written, after checking that the
# README's set-up command (toolchains/run-main.sh) builds every executable it names. Over Cyclone
# DDS on loopback (the block sets CYCLONEDDS_URI itself), domain 7 as the README says.
if(MF_BUILD_APPS AND TARGET motionflow-node AND TARGET motionflow AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME docs:readme_cell
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_cell.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/readme_cell)
  set_tests_properties(docs:readme_cell PROPERTIES TIMEOUT 120 LABELS "docs;e2e")
endif()
