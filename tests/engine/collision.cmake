# engine/collision: FCL capsule-chain vs phantom mesh, contact events.
add_project_test(test_collision SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_collision.cpp
  LIBS ctcr::engine ctcr::scenes LABELS unit TIMEOUT 120)
add_project_bench(bench_collision SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_collision.cpp
  LIBS ctcr::engine ctcr::scenes)
