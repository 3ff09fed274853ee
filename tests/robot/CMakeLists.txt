# Robot library tests. physics: known answers; unit: logic; slow: full-size runs.
add_project_test(test_kinematics SOURCES test_kinematics.cpp LIBS ctcr::robot LABELS physics TIMEOUT 120)
add_project_test(test_joint_limits SOURCES test_joint_limits.cpp LIBS ctcr::robot LABELS unit)
add_project_test(test_jacobian SOURCES test_jacobian.cpp LIBS ctcr::robot LABELS physics)
add_project_test(test_wdls SOURCES test_wdls.cpp LIBS ctcr::robot LABELS unit)
