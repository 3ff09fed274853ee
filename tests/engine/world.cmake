# The world's parts and the world itself.
add_project_test(test_actuators SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_actuators.cpp LIBS ctcr::engine LABELS unit)
add_project_test(test_suction SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_suction.cpp LIBS ctcr::engine LABELS unit)
add_project_test(test_plant SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_plant.cpp LIBS ctcr::engine LABELS unit)
add_project_test(test_tube_body SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tube_body.cpp LIBS ctcr::engine LABELS unit)
add_project_test(test_world SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_world.cpp LIBS ctcr::engine LABELS physics TIMEOUT 900)
add_project_test(test_tube_contact SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_tube_contact.cpp LIBS ctcr::engine LABELS physics)
add_project_test(test_mass_properties SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_mass_properties.cpp LIBS ctcr::engine LABELS unit)
add_project_test(test_phantom_body SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_phantom_body.cpp LIBS ctcr::engine LABELS physics)
