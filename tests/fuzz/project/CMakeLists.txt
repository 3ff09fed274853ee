# The fuzz targets of tests/fuzz/, a project of their own: libFuzzer needs clang
# (-fsanitize=fuzzer), and the main build is GCC's. It compiles only the loaders' sources
# (the plan loader with the config layer and the scenario files, and the record reader),
# instrumented with -fsanitize=fuzzer,address,undefined; and the tables and the report that
# `report` makes of the records read. tests/fuzz/CMakeLists.txt builds it
# as an ExternalProject with Debian's clang++ and registers the run (test_fuzz_loaders).
cmake_minimum_required(VERSION 3.22)
project(ctcr_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CTCR_SOURCE_DIR)
  message(FATAL_ERROR "CTCR_SOURCE_DIR must name the ctcr-suction checkout")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)   # GCC-built, uninstrumented: libFuzzer guides on our code
find_package(nlohmann_json 3 REQUIRED)

# Every undefined-behaviour check aborts (a fuzzer finding, not a log line).
set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                -fno-omit-frame-pointer -g)
set(S ${CTCR_SOURCE_DIR})

add_library(fuzz_loaders STATIC
  ${S}/experiments/plan.cpp ${S}/experiments/record_io.cpp ${S}/tools/config/yaml.cpp
  ${S}/experiments/results.cpp ${S}/experiments/report.cpp ${S}/experiments/paper_table2.cpp
  ${S}/scenes/scenario.cpp ${S}/scenes/phantom.cpp ${S}/scenes/fill.cpp
  ${S}/scenes/mesher.cpp ${S}/scenes/triangle_mesh.cpp)
target_include_directories(fuzz_loaders PUBLIC ${S})
# The library itself: instrumented, without libFuzzer's main.
target_compile_options(fuzz_loaders PRIVATE
  -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer -g)
target_compile_definitions(fuzz_loaders PRIVATE CTCR_SCENES_DATA_DIR="${S}/scenes/data")
target_link_libraries(fuzz_loaders PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)

foreach(t plan record)
  add_executable(fuzz_${t} ${S}/tests/fuzz/fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE ${_fuzz_flags})
  target_link_options(fuzz_${t} PRIVATE ${_fuzz_flags})
  target_link_libraries(fuzz_${t} PRIVATE fuzz_loaders)
endforeach()
target_compile_definitions(fuzz_plan PRIVATE CTCR_FUZZ_PLAN_DIR="${S}/experiments")
