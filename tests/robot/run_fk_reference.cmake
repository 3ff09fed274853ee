# Runs ctcr_fk on the six reference rows and checks the contract: exit code 0,
# one output row per input row, and every tip within the published tolerance
# of the reference tips of ctcr-conventions.md ("A correct implementation of
# the model above reproduces them within 0.05 mm"). CMake has integer
# arithmetic only, so positions are compared in nm.
set(tolerance_nm 50000)  # 0.05 mm, the conventions' tolerance
# Reference tips (x y z, mm), in the order of robot/data/reference_rows.txt.
set(expected
  "12.527 0.000 97.204"
  "-0.786 0.000 98.833"
  "7.272 6.043 97.914"
  "9.526 16.444 126.027"
  "9.991 -3.124 80.741"
  "-5.925 0.000 108.267")

# A decimal number in mm (at most 6 decimals) as an integer in nm.
function(mm_to_nm value out)
  if(NOT value MATCHES "^(-?)([0-9]+)(\\.([0-9]*))?$")
    message(FATAL_ERROR "not a number: '${value}'")
  endif()
  set(sign "${CMAKE_MATCH_1}")
  set(whole "${CMAKE_MATCH_2}")
  set(frac "${CMAKE_MATCH_4}000000")
  string(SUBSTRING "${frac}" 0 6 frac)
  string(REGEX REPLACE "^0+" "" digits "${whole}${frac}")  # no leading zeros for math()
  if(digits STREQUAL "")
    set(digits 0)
  endif()
  math(EXPR nm "${sign}${digits}")
  set(${out} ${nm} PARENT_SCOPE)
endfunction()

execute_process(COMMAND ${FK} ${INPUT} --tubes ${TUBES}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ctcr_fk exited ${rc}\nstdout:\n${out}\nstderr:\n${err}")
endif()
string(REGEX MATCHALL "[^\n]+" rows "${out}")
list(LENGTH rows n)
list(LENGTH expected n_expected)
if(NOT n EQUAL n_expected)
  message(FATAL_ERROR "expected ${n_expected} output rows, got ${n}:\n${out}")
endif()
math(EXPR last "${n} - 1")
set(failures "")
foreach(i RANGE ${last})
  list(GET rows ${i} row)
  list(GET expected ${i} want)
  math(EXPR row_no "${i} + 1")  # 1-based, as in the conventions' table
  separate_arguments(got_fields UNIX_COMMAND "${row}")
  separate_arguments(want_fields UNIX_COMMAND "${want}")
  list(LENGTH got_fields n_fields)
  if(NOT n_fields EQUAL 7)
    message(FATAL_ERROR "row ${row_no}: expected x y z qw qx qy qz, got '${row}'")
  endif()
  foreach(k 0 1 2)
    list(GET got_fields ${k} g)
    list(GET want_fields ${k} w)
    mm_to_nm(${g} g_nm)
    mm_to_nm(${w} w_nm)
    math(EXPR d "${g_nm} - ${w_nm}")
    if(d LESS 0)
      math(EXPR d "-${d}")
    endif()
    if(d GREATER tolerance_nm)
      string(APPEND failures "row ${row_no} coordinate ${k}: ${g} mm, reference ${w} mm (off by ${d} nm)\n")
    endif()
  endforeach()
endforeach()
if(NOT failures STREQUAL "")
  message(FATAL_ERROR "tips outside 0.05 mm of ctcr-conventions.md:\n${failures}output:\n${out}")
endif()
