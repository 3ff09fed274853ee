# Renderer part of ctcr::engine: its sources (engine/render/) are in the library by
# engine/CMakeLists.txt's glob, which leaves out engine/bench/ (programs with their own
# main()). Here: the frame-time benchmark and the culler's compile option.
add_project_bench(bench_render SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_render.cpp
                  LIBS ctcr::engine)
# The liquid culler's pixel loops vectorise only when sqrt need not set errno
# (nothing reads it).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/render/liquid_cull.cpp
                            PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
