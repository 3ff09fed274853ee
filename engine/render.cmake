# Renderer part of ctcr::engine (its sources are globbed by engine/CMakeLists.txt):
# the frame-time benchmark. The glob also catches engine/bench/*.cpp, which are
# programs with their own main(), so take them out of the library here.
get_target_property(_ctcr_engine_srcs ctcr_engine SOURCES)
list(FILTER _ctcr_engine_srcs EXCLUDE REGEX "/engine/bench/")
set_target_properties(ctcr_engine PROPERTIES SOURCES "${_ctcr_engine_srcs}")
add_project_bench(bench_render SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_render.cpp
                  LIBS ctcr::engine)
# The liquid culler's pixel loops vectorise only when sqrt need not set errno
# (nothing reads it).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/render/liquid_cull.cpp
                            PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
