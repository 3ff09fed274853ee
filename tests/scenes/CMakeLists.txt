# scenes/: phantom SDF and mesh, mesher, triangle mesh, fill, scenario files.
add_project_test(test_phantom SOURCES test_phantom.cpp LIBS ctcr::scenes LABELS unit)
add_project_test(test_mesher SOURCES test_mesher.cpp LIBS ctcr::scenes LABELS unit)
add_project_test(test_triangle_mesh SOURCES test_triangle_mesh.cpp LIBS ctcr::scenes LABELS unit)
add_project_test(test_fill SOURCES test_fill.cpp LIBS ctcr::scenes LABELS unit)
add_project_test(test_scenario SOURCES test_scenario.cpp LIBS ctcr::scenes LABELS unit)
