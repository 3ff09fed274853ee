# ctcr::robot -- CTCR kinetostatics, Jacobian, WDLS, lookup table, hybrid IK.
# Depends on Eigen only; the tools add ctcr::config and CLI11.
add_library(ctcr_robot STATIC
  ctcr_model.cpp
  detail/backbone.cpp
  detail/loaded_shooting.cpp
  detail/shooting.cpp
  kinematics.cpp
  statics.cpp
  joint_limits.cpp
  jacobian.cpp
  wdls.cpp
  lookup_table.cpp
  hybrid_ik.cpp)
add_library(ctcr::robot ALIAS ctcr_robot)
target_include_directories(ctcr_robot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctcr_robot PUBLIC Eigen3::Eigen)

# Row parsing and the run loop of ctcr_fk, a library so the tests can call it.
add_library(ctcr_robot_tools STATIC tools/fk_rows.cpp)
target_include_directories(ctcr_robot_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctcr_robot_tools PUBLIC ctcr::robot)

add_executable(ctcr_fk tools/ctcr_fk.cpp)
target_link_libraries(ctcr_fk PRIVATE ctcr_robot_tools ctcr::config CLI11::CLI11)

add_executable(ctcr_ik tools/ctcr_ik.cpp)
target_link_libraries(ctcr_ik PRIVATE ctcr_robot_tools ctcr::config CLI11::CLI11)

add_project_bench(bench_robot SOURCES bench/bench_robot.cpp LIBS ctcr::robot)
