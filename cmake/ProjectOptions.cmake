# Compiler options shared by every target.
option(CTCR_NATIVE "Build every translation unit with -march=native" ON)
set(CTCR_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter
  -Wno-restrict)  # GCC 12 false positives inside libstdc++ string code
# One -march for all translation units: Eigen objects passed between units
# built with different vector widths are silently wrong (robot-notes.md).
if(CTCR_NATIVE)
  add_compile_options(-march=native)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

if(CTCR_SANITIZE)
  message(STATUS "Sanitizers: ${CTCR_SANITIZE}")
  add_compile_options(-fsanitize=${CTCR_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CTCR_SANITIZE})
endif()
