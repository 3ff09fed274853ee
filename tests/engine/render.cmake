# engine/render: renderer, paper camera, dataset export. (Restored from the configure log
# by the controller helper after it deleted this file by accident at 20:01 UTC; please verify.)
add_project_test(test_render SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render.cpp
  LIBS ctcr::engine LABELS unit)
add_project_test(test_render_camera SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render_camera.cpp
  LIBS ctcr::engine LABELS unit)
add_project_test(test_render_dataset SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_render_dataset.cpp
  LIBS ctcr::engine LABELS unit)
