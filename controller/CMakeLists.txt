# ctcr::controller -- vision (blood, tube and ring segmentation, back-projection),
# the four-state decision unit and the command path through the robot's hybrid
# IK. Links robot/ and OpenCV only (OpenCV stays PRIVATE: public headers use
# plain structs), so it runs unchanged on simulated, recorded and live frames.
add_library(ctcr_controller STATIC
  blood_segmentation.cpp
  camera_geometry.cpp
  colour_segmenter.cpp
  command_path.cpp
  controller.cpp
  decision_unit.cpp
  liquid_window.cpp
  tip_estimator.cpp
  detail/mask_ops.cpp)
add_library(ctcr::controller ALIAS ctcr_controller)
target_include_directories(ctcr_controller PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctcr_controller
  PUBLIC ctcr::robot
  PRIVATE opencv::imgproc opencv::core)

# ctcr_replay DATASET_DIR: the controller over a recorded dataset folder.
add_executable(ctcr_replay tools/ctcr_replay.cpp)
target_link_libraries(ctcr_replay PRIVATE ctcr::controller ctcr::config
  nlohmann_json::nlohmann_json CLI11::CLI11 opencv::imgcodecs opencv::imgproc opencv::core)

add_project_bench(bench_controller SOURCES bench/bench_controller.cpp
  LIBS ctcr::controller opencv::core)
