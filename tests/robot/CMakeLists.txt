# Robot library tests. physics: known answers; unit: logic; slow: full-size runs.
add_project_test(test_kinematics SOURCES test_kinematics.cpp LIBS ctcr::robot LABELS physics TIMEOUT 120)
