# The Python module (python/): pytest on a tiny world, and the example's
# submission against the command line's.
add_test(NAME python_module
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_test.sh $<TARGET_FILE:proca> ${CMAKE_CURRENT_BINARY_DIR}/world
          ${Python3_EXECUTABLE} ${CMAKE_BINARY_DIR}/python ${PROJECT_SOURCE_DIR})
set_tests_properties(python_module PROPERTIES ENVIRONMENT "${PROCA_TEST_ENVIRONMENT}" TIMEOUT 900 COST 60)
