# ctcr::fluid -- DFSPH particle fluid; Eigen + std::thread only (see README.md).
# One stage of the sub-step per file (README.md, "Layout"; detail/solver.h).
add_library(ctcr_fluid STATIC
  fluid.cpp
  model.cpp
  time_step.cpp
  neighbours.cpp
  contacts.cpp
  density.cpp
  pressure_operator.cpp
  pressure_solve.cpp
  pressure_cg.cpp
  pressure_gmres.cpp
  forces.cpp
  integrate.cpp
  sink_source.cpp
  sleep.cpp
  baked_sdf.cpp
  seeding.cpp
  wall_film.cpp
  thread_pool.cpp)
add_library(ctcr::fluid ALIAS ctcr_fluid)
target_include_directories(ctcr_fluid PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctcr_fluid PUBLIC Eigen3::Eigen PRIVATE Threads::Threads)
# sqrt without errno, so pair loops can vectorise (results unchanged: sqrt is exact).
target_compile_options(ctcr_fluid PRIVATE -fno-math-errno -fopenmp-simd)

add_project_bench(bench_fluid SOURCES bench/bench_fluid.cpp LIBS ctcr::fluid)
# Stability / cost probe (plain program): chooses dt_max by measurement (README).
add_executable(fluid_probe bench/fluid_probe.cpp)
target_link_libraries(fluid_probe PRIVATE ctcr::fluid CLI11::CLI11)
add_executable(drop_probe bench/drop_probe.cpp)
target_link_libraries(drop_probe PRIVATE ctcr::fluid CLI11::CLI11)
# The wall volume at flat walls and edges against a fine quadrature (README, Known defects).
add_executable(wall_volume_probe bench/wall_volume_probe.cpp)
target_link_libraries(wall_volume_probe PRIVATE ctcr::fluid CLI11::CLI11)
