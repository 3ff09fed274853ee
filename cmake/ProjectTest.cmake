# add_project_test(<name> SOURCES <files...> LIBS <targets...>
#                  LABELS <unit|physics|e2e|slow...> [ARGS <args...>] [TIMEOUT <s>])
# Builds one GoogleTest executable per test file and registers it with CTest.
# Label `slow` marks full-size regressions that `make test` leaves out; give
# each of them a small version without the label so the default run covers it.
set(CTCR_TEST_LABELS unit physics e2e slow bench)
# Timeouts are sized for Release; sanitizer builds run the same tests several
# times slower (test_world: 150 s Release, over 15 min with ASan+UBSan).
if(CTCR_SANITIZE)
  set(_ctcr_default_scale 10)
else()
  set(_ctcr_default_scale 1)
endif()
set(CTCR_TEST_TIMEOUT_SCALE ${_ctcr_default_scale} CACHE STRING
  "Factor applied to every test timeout (10 by default with sanitizers)")

# ctcr_scaled_timeout(<out-var> <seconds>): seconds * CTCR_TEST_TIMEOUT_SCALE,
# for tests registered with add_test directly.
function(ctcr_scaled_timeout out seconds)
  math(EXPR v "${seconds} * ${CTCR_TEST_TIMEOUT_SCALE}")
  set(${out} ${v} PARENT_SCOPE)
endfunction()

function(add_project_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS;ARGS" ${ARGN})
  if(NOT T_SOURCES)
    message(FATAL_ERROR "add_project_test(${name}): SOURCES is required")
  endif()
  if(NOT T_LABELS)
    message(FATAL_ERROR "add_project_test(${name}): LABELS is required (${CTCR_TEST_LABELS})")
  endif()
  foreach(l ${T_LABELS})
    if(NOT l IN_LIST CTCR_TEST_LABELS)
      message(FATAL_ERROR "add_project_test(${name}): unknown label '${l}', allowed: ${CTCR_TEST_LABELS}")
    endif()
  endforeach()
  if(NOT TARGET ${name})
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  ctcr_scaled_timeout(T_TIMEOUT ${T_TIMEOUT})
  add_test(NAME ${name} COMMAND ${name} ${T_ARGS})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    ENVIRONMENT "CTCR_SOURCE_DIR=${PROJECT_SOURCE_DIR};CTCR_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
endfunction()

# add_project_bench(<name> SOURCES ... LIBS ...): a Google Benchmark program.
# Benchmarks are never timed tests; `make bench` runs them.
function(add_project_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
endfunction()
