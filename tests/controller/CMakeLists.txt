# controller/: one test per unit (synthetic_frames.h paints frames with known masks).
add_project_test(test_camera_geometry SOURCES test_camera_geometry.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_blood_segmentation SOURCES test_blood_segmentation.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_colour_segmenter SOURCES test_colour_segmenter.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_tip_estimator SOURCES test_tip_estimator.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_decision_unit SOURCES test_decision_unit.cpp
  LIBS ctcr::controller LABELS unit)
add_project_test(test_controller SOURCES test_controller.cpp
  LIBS ctcr::controller LABELS unit TIMEOUT 120)
add_project_test(test_controller_config SOURCES test_controller_config.cpp
  LIBS ctcr::controller ctcr::config LABELS unit)
