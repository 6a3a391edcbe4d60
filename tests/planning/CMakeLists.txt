# Planning: kinematics of the bundled URDFs (host: urdfdom) and the planner over the fixture
# model as the controller loads it (every target).
mf_add_test(test_planner SOURCES test_planner.cpp LIBS motionflow_port motionflow_apps_common)
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# Partner prediction with trained models: the planner's predicted prior, the fixture predictor,
# the trainer's leave-one-out calibration (a Cartesian robot: no URDF, every target).
mf_add_test(test_prediction SOURCES test_prediction.cpp LIBS motionflow_port motionflow_apps_common motionflow_train)
target_include_directories(test_prediction PRIVATE ${PROJECT_SOURCE_DIR}/tests)
if(TARGET motionflow_robots)
  mf_add_test(test_kinematics SOURCES test_kinematics.cpp LIBS motionflow_robots)
  target_include_directories(test_kinematics PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  mf_add_test(test_planning_train SOURCES test_planning_train.cpp LIBS motionflow_robots)
  target_include_directories(test_planning_train PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()

# motionflow-bench's numeric options: a value that is not a number, or out of range, is named.
if(MF_BUILD_APPS)
  add_test(NAME bench:bad_margin COMMAND motionflow-bench --bound --margin abc)
  set_tests_properties(bench:bad_margin PROPERTIES PASS_REGULAR_EXPRESSION "--margin: not a number: 'abc'")
  add_test(NAME bench:bad_pushes COMMAND motionflow-bench --pushes 99999999999)
  set_tests_properties(bench:bad_pushes PROPERTIES PASS_REGULAR_EXPRESSION "--pushes: 99999999999 is outside 0 to 1000000000")
endif()

# The worst-case instruction bound (docs/architecture.md "Cost"): motionflow-bench --bound on the
# MCU model, counted by callgrind (about 2 s). Native unsanitized builds only: valgrind cannot run
# qemu-emulated or ASan binaries. Skipped, with the reason printed, where valgrind is missing.
if(MF_BUILD_APPS AND NOT CMAKE_CROSSCOMPILING AND NOT MF_SANITIZE)
  set(_mf_bound $<TARGET_FILE:motionflow-bench> --mcu --bound --plans 3 --pushes 20 --check)
  add_test(NAME bench:worst_case_bound COMMAND ${_mf_bound})
  set_tests_properties(bench:worst_case_bound PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  # The check can fail: with the bound 5 % below the formula, both measured worst cases exceed it.
  add_test(NAME bench:worst_case_bound_can_fail COMMAND ${_mf_bound} --margin -0.05)
  set_tests_properties(bench:worst_case_bound_can_fail PROPERTIES
    PASS_REGULAR_EXPRESSION "worst-case update exceeds its bound.*worst-case replan exceeds its bound"
    SKIP_REGULAR_EXPRESSION "cannot start valgrind" TIMEOUT 300)
endif()

# motionflow-bench's figures beside their arithmetic work (bench_output.sh): the GPs' actual sizes
# (as `motionflow inspect` lists them), the counts that follow from them, each ratio against its
# count, the replan beside the exact reference. Timed mode (about 3 s) and --bound (callgrind,
# native unsanitized builds only; skipped where valgrind is missing).
if(MF_BUILD_APPS AND TARGET motionflow)
  add_test(NAME bench:output_fields
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_output.sh $<TARGET_FILE:motionflow-bench> $<TARGET_FILE:motionflow>
                   ${PROJECT_SOURCE_DIR}/fixtures ${CMAKE_CURRENT_BINARY_DIR}/bench_output_fields)
  set_tests_properties(bench:output_fields PROPERTIES TIMEOUT 120)
  if(NOT CMAKE_CROSSCOMPILING AND NOT MF_SANITIZE)
    add_test(NAME bench:output_fields_bound
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_output.sh $<TARGET_FILE:motionflow-bench> $<TARGET_FILE:motionflow>
                     ${PROJECT_SOURCE_DIR}/fixtures ${CMAKE_CURRENT_BINARY_DIR}/bench_output_fields_bound bound)
    set_tests_properties(bench:output_fields_bound PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
  endif()
endif()
