# test_fuzz_loaders: libFuzzer over the plan loader and the record reader (README.md here).
# libFuzzer needs clang, the main build is GCC's: the fuzzers are a project of their own
# (project/), built with Debian's clang++ as an ExternalProject of the default build, so
# `make test` builds and runs them. Without clang or its libFuzzer runtime (both installed
# by tools/bootstrap.sh) the test is skipped (77) and says why.
include(ExternalProject)
find_program(CTCR_FUZZ_CXX NAMES clang++-14 clang++ DOC "clang++ for the libFuzzer targets")
set(_fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/project)
set(_fuzz_why "")
if(NOT CTCR_FUZZ_CXX)
  set(_fuzz_why "clang++ not found (tools/bootstrap.sh installs clang-14)")
else()
  # libFuzzer's runtime ships apart from clang on Debian 12 (libclang-rt-14-dev).
  execute_process(COMMAND ${CTCR_FUZZ_CXX} -print-resource-dir
                  OUTPUT_VARIABLE _fuzz_res OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  file(GLOB _fuzz_rt "${_fuzz_res}/lib/linux/libclang_rt.fuzzer-*.a")
  if(NOT _fuzz_res)
    set(_fuzz_why "${CTCR_FUZZ_CXX} is not a working clang++ (-print-resource-dir gave nothing)")
  elseif(NOT _fuzz_rt)
    set(_fuzz_why "${CTCR_FUZZ_CXX} has no libFuzzer runtime in ${_fuzz_res}/lib/linux (tools/bootstrap.sh installs libclang-rt-14-dev)")
  endif()
endif()

if(_fuzz_why STREQUAL "")
  ExternalProject_Add(ctcr_fuzzers
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/project
    BINARY_DIR ${_fuzz_bin}
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${CTCR_FUZZ_CXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
               -DCTCR_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    BUILD_ALWAYS ON        # its sources are the main project's: let its own make decide
    INSTALL_COMMAND ""
    USES_TERMINAL_BUILD OFF)
else()
  message(STATUS "test_fuzz_loaders will be skipped: ${_fuzz_why}")
  file(MAKE_DIRECTORY ${_fuzz_bin})
  file(WRITE ${_fuzz_bin}/SKIPPED "${_fuzz_why}")
endif()

add_test(NAME test_fuzz_loaders
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${_fuzz_bin} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/work)
ctcr_scaled_timeout(_timeout_test_fuzz_loaders 240)
set_tests_properties(test_fuzz_loaders PROPERTIES LABELS unit TIMEOUT ${_timeout_test_fuzz_loaders}
  SKIP_RETURN_CODE 77 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
