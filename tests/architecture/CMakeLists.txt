# The folder graph (core <- port <- apps libraries <- executables) checked on every build's tests.
add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DMF_SOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
