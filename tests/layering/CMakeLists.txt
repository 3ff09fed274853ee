# The layering rule as a test, with its own negative cases.
add_test(NAME test_layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_layering.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(test_layering PROPERTIES LABELS unit)
