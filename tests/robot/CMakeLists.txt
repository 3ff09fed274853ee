# Robot library tests. physics: known answers; unit: logic; slow: full-size runs.
add_project_test(test_kinematics SOURCES test_kinematics.cpp LIBS ctcr::robot LABELS physics TIMEOUT 120)
add_project_test(test_joint_limits SOURCES test_joint_limits.cpp LIBS ctcr::robot LABELS unit)
add_project_test(test_statics SOURCES test_statics.cpp LIBS ctcr::robot LABELS physics)
add_project_test(test_jacobian SOURCES test_jacobian.cpp LIBS ctcr::robot LABELS physics)
add_project_test(test_wdls SOURCES test_wdls.cpp LIBS ctcr::robot LABELS unit)
add_project_test(test_lookup_table SOURCES test_lookup_table.cpp LIBS ctcr::robot LABELS unit)
add_project_test(test_hybrid_ik SOURCES test_hybrid_ik.cpp LIBS ctcr::robot LABELS physics TIMEOUT 300
  ARGS --gtest_filter=-HybridIkSlow.*)
# The same executable, full size: 2000 targets from home with the default
# 100000-sample table (issue 3). ~5 s CPU, so it stays in the default suite.
add_test(NAME test_hybrid_ik_2000 COMMAND test_hybrid_ik --gtest_filter=HybridIkSlow.*)
ctcr_scaled_timeout(_timeout_test_hybrid_ik_2000 600)
set_tests_properties(test_hybrid_ik_2000 PROPERTIES LABELS physics TIMEOUT ${_timeout_test_hybrid_ik_2000})
add_project_test(test_fk_rows SOURCES test_fk_rows.cpp LIBS ctcr_robot_tools LABELS unit)

# The ctcr_fk tool itself: reference rows exit 0 and print all six of the
# conventions' tips within their 0.05 mm; a file with malformed rows reports
# them, prints the good rows and exits non-zero.
add_test(NAME ctcr_fk_reference_rows COMMAND ${CMAKE_COMMAND} -DFK=$<TARGET_FILE:ctcr_fk>
  -DINPUT=${PROJECT_SOURCE_DIR}/robot/data/reference_rows.txt -DTUBES=${PROJECT_SOURCE_DIR}/robot/data/table1.yaml
  -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fk_reference.cmake)
ctcr_scaled_timeout(_timeout_ctcr_fk_reference_rows 60)
set_tests_properties(ctcr_fk_reference_rows PROPERTIES LABELS e2e TIMEOUT ${_timeout_ctcr_fk_reference_rows})
add_test(NAME ctcr_fk_malformed_rows COMMAND ${CMAKE_COMMAND} -DFK=$<TARGET_FILE:ctcr_fk>
  -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/malformed_rows.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fk_malformed.cmake)
ctcr_scaled_timeout(_timeout_ctcr_fk_malformed_rows 60)
set_tests_properties(ctcr_fk_malformed_rows PROPERTIES LABELS e2e TIMEOUT ${_timeout_ctcr_fk_malformed_rows})
