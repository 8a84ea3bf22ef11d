# The library's own tests: tests/proca/localizer_test.cc is compiled into
# the mapping suite's executable (tests/mapping/), whose fixture builds the
# tiny map it needs once.

# cmake --install, then examples/ built on its own against the installed
# tree and run on the tiny preset (about a minute).
add_test(NAME library_install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh $<TARGET_FILE:proca> ${CMAKE_CURRENT_BINARY_DIR}/install
          ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${Python3_EXECUTABLE}")
set_tests_properties(library_install PROPERTIES ENVIRONMENT ${PROCA_TEST_ENVIRONMENT} TIMEOUT 900 COST 60)
