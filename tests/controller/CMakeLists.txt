# controller/: one test per unit (synthetic_frames.h paints frames with known masks).
add_project_test(test_camera_geometry SOURCES test_camera_geometry.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_blood_segmentation SOURCES test_blood_segmentation.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_colour_segmenter SOURCES test_colour_segmenter.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_tip_estimator SOURCES test_tip_estimator.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_command_path SOURCES test_command_path.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_decision_unit SOURCES test_decision_unit.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_controller SOURCES test_controller.cpp
  LIBS ctcr::controller LABELS unit TIMEOUT 120)
add_project_test(test_controller_config SOURCES test_controller_config.cpp
  LIBS ctcr::controller ctcr::config LABELS unit)
# The replay tool on a dataset folder written by the test (own main: takes the tool's path).
add_executable(test_replay test_replay.cpp)
target_link_libraries(test_replay PRIVATE ctcr::controller GTest::gtest nlohmann_json::nlohmann_json
  opencv::imgcodecs opencv::imgproc opencv::core)
add_dependencies(test_replay ctcr_replay)
add_project_test(test_replay SOURCES test_replay.cpp ARGS $<TARGET_FILE:ctcr_replay> LABELS unit)
# Against the renderer's ground truth on the four phantoms (frames from ctcr::engine;
# the controller library itself never links it).
get_target_property(_ctcr_engine_type ctcr_engine TYPE)
if(_ctcr_engine_type STREQUAL "STATIC_LIBRARY" AND EXISTS ${PROJECT_SOURCE_DIR}/engine/render/renderer.cpp)
  add_project_test(test_segmentation_rendered SOURCES test_segmentation_rendered.cpp
    LIBS ctcr::controller ctcr::engine ctcr::scenes LABELS e2e TIMEOUT 600)
endif()
