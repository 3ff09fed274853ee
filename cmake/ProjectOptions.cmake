# Compiler options shared by every target.
# Results must not depend on the machine that built them: the reference tables are
# compared bit for bit. With -march=native GCC picked the vector width and, through
# -mtune, where to fuse multiply-adds per CPU, and the same plan gave other records on
# another CPU (fluid_probe digests differ between -mtune=znver3 and generic; with
# -ffp-contract=off they agree for -march=x86-64, x86-64-v3 and native). So: one
# instruction set for every x86-64 build, generic tuning, and no contraction.
option(CTCR_NATIVE "Build for this CPU (-march=native); records may differ from the pinned build's" OFF)
set(CTCR_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter
  -Wno-restrict)  # GCC 12 false positives inside libstdc++ string code
add_compile_options(-ffp-contract=off)
# One -march for all translation units: Eigen objects passed between units
# built with different vector widths are silently wrong (robot-notes.md).
if(CTCR_NATIVE)
  add_compile_options(-march=native)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  add_compile_options(-march=x86-64-v3 -mtune=generic)  # AVX2 + FMA: Haswell, Zen 1 and later
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# What, besides the sources, decides the floating-point results. Caches of computed
# data (the IK lookup table) are keyed by it, so one build never reads another's.
# run.json names it too.
set(CTCR_BUILD_ID "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_SYSTEM_PROCESSOR} native=${CTCR_NATIVE}")
add_compile_definitions(CTCR_BUILD_ID="${CTCR_BUILD_ID}")

if(CTCR_SANITIZE)
  message(STATUS "Sanitizers: ${CTCR_SANITIZE}")
  add_compile_options(-fsanitize=${CTCR_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CTCR_SANITIZE})
endif()
