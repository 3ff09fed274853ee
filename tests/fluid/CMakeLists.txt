# Fluid tests: kernels (unit), physics regressions (small, default) and a slow dam break.
add_project_test(test_kernels SOURCES test_kernels.cpp LIBS ctcr::fluid LABELS unit)
add_project_test(test_shapes SOURCES test_shapes.cpp LIBS ctcr::fluid LABELS unit)
add_project_test(test_neighbour_slices SOURCES test_neighbour_slices.cpp LIBS ctcr::fluid LABELS unit)
add_project_test(test_neighbour_runs SOURCES test_neighbour_runs.cpp LIBS ctcr::fluid LABELS unit)
add_project_test(test_nearly_sorted SOURCES test_nearly_sorted.cpp LIBS ctcr::fluid LABELS unit)
add_project_test(test_damped_cosine_fit SOURCES test_damped_cosine_fit.cpp LIBS ctcr::fluid LABELS unit)
add_project_test(test_wall_volume SOURCES test_wall_volume.cpp LIBS ctcr::fluid LABELS unit)
add_project_test(test_thread_pool SOURCES test_thread_pool.cpp LIBS ctcr::fluid LABELS unit TIMEOUT 120)
foreach(t hydrostatic closed_box sink moving_boundary determinism surface_tension wall_friction time_step
    sleep wall_film wall_clearance spill)
  add_project_test(test_${t} SOURCES test_${t}.cpp LIBS ctcr::fluid LABELS physics TIMEOUT 300)
endforeach()
add_project_test(test_dam_break SOURCES test_dam_break.cpp LIBS ctcr::fluid LABELS physics
  ARGS --gtest_filter=DamBreak.* TIMEOUT 300)
