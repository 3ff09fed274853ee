# Renderer tests (engine/render/): geometry and calibration of the frames,
# labels, occlusion, determinism, errors; paper camera; dataset export.
add_project_test(test_render SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render.cpp
                 LIBS ctcr::engine LABELS physics TIMEOUT 120)
add_project_test(test_render_camera SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render_camera.cpp
                 LIBS ctcr::engine LABELS unit TIMEOUT 60)
add_project_test(test_render_dataset SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render_dataset.cpp
                 LIBS ctcr::engine LABELS unit TIMEOUT 60)
add_project_test(test_render_liquid_cull SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render_liquid_cull.cpp
                 LIBS ctcr::engine LABELS physics TIMEOUT 120)
add_project_test(test_render_video SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render_video.cpp
                 LIBS ctcr::engine LABELS unit TIMEOUT 60)
