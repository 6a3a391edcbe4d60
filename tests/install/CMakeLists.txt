# The installed package works for another CMake project, and the README's example program builds
# against it and runs (host builds only; not with sanitizers: the installed archives would need
# the consumer to link the sanitizer runtimes too; only with the install rules, MF_INSTALL).
if(MF_INSTALL AND NOT CMAKE_CROSSCOMPILING AND NOT MF_SANITIZE)
  add_test(NAME install:find_package_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/consumer)
  set_tests_properties(install:find_package_consumer PROPERTIES TIMEOUT 300 LABELS install)
endif()
