# Tests of experiments/: plans, selection, records, tables, runner, report,
# CLI (all with a deterministic fake trial, no simulation), and the notebook
# exporter run by Debian's python3 on a small results directory.
add_library(ctcr_experiments_fake STATIC fake_trial.cpp)
target_link_libraries(ctcr_experiments_fake PUBLIC ctcr::experiments_core)
target_compile_definitions(ctcr_experiments_fake PUBLIC
  CTCR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(unit trial plan selection cost record_io results runner report merge cli progress_display job_thread child_process)
  add_project_test(test_${unit} SOURCES test_${unit}.cpp
    LIBS ctcr_experiments_fake nlohmann_json::nlohmann_json LABELS unit TIMEOUT 120)
endforeach()

add_project_test(test_faults SOURCES test_faults.cpp LIBS ctcr_experiments_faults ctcr::config LABELS unit)

# A results directory made by the real CLI with the fake trial, then the
# notebook written and executed to HTML from it.
add_executable(make_fake_results make_fake_results.cpp)
target_link_libraries(make_fake_results PRIVATE ctcr_experiments_fake)
set(_nb_dir ${CMAKE_CURRENT_BINARY_DIR}/notebook_results)
add_test(NAME experiments_fake_results
  COMMAND ${CMAKE_COMMAND} -E env CTCR_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:make_fake_results> ${_nb_dir})
ctcr_scaled_timeout(_timeout_experiments_fake_results 60)
set_tests_properties(experiments_fake_results PROPERTIES LABELS e2e TIMEOUT ${_timeout_experiments_fake_results}
  FIXTURES_SETUP fake_results)
add_test(NAME test_export_notebook
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_export_notebook.py
          ${PROJECT_SOURCE_DIR}/notebooks_export/export_notebook.py ${_nb_dir})
ctcr_scaled_timeout(_timeout_test_export_notebook 240)
set_tests_properties(test_export_notebook PROPERTIES LABELS e2e TIMEOUT ${_timeout_test_export_notebook}
  FIXTURES_REQUIRED fake_results)

# The real closed loop (engine + controller) through the `ctcr-suction` program.
add_test(NAME test_closed_loop_removal
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_closed_loop.py removal
          $<TARGET_FILE:ctcr-suction> ${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_bowl.yaml
          ${CMAKE_CURRENT_BINARY_DIR}/closed_loop_removal)
ctcr_scaled_timeout(_timeout_test_closed_loop_removal 900)
set_tests_properties(test_closed_loop_removal PROPERTIES LABELS e2e TIMEOUT ${_timeout_test_closed_loop_removal}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# Placements that no plan of the paper's has (issue 39): the coarse Terrain Flat turned
# 37 deg in the default suite, the 16 trials of experiments/generalisation.yaml at 0.5 mm
# under `slow`.
add_test(NAME test_generalisation_coarse
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_closed_loop.py generalisation
          $<TARGET_FILE:ctcr-suction> ${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_generalisation.yaml
          ${CMAKE_CURRENT_BINARY_DIR}/generalisation_coarse)
ctcr_scaled_timeout(_timeout_test_generalisation_coarse 900)
set_tests_properties(test_generalisation_coarse PROPERTIES LABELS e2e
  TIMEOUT ${_timeout_test_generalisation_coarse} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME test_generalisation
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_closed_loop.py generalisation
          $<TARGET_FILE:ctcr-suction> ${PROJECT_SOURCE_DIR}/experiments/generalisation.yaml
          ${CMAKE_CURRENT_BINARY_DIR}/generalisation)
ctcr_scaled_timeout(_timeout_test_generalisation 14400)
set_tests_properties(test_generalisation PROPERTIES LABELS slow
  TIMEOUT ${_timeout_test_generalisation} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME test_closed_loop_determinism
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_closed_loop.py determinism
          $<TARGET_FILE:ctcr-suction> ${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_short.yaml
          ${CMAKE_CURRENT_BINARY_DIR}/closed_loop_determinism)
ctcr_scaled_timeout(_timeout_test_closed_loop_determinism 900)
set_tests_properties(test_closed_loop_determinism PROPERTIES LABELS e2e TIMEOUT ${_timeout_test_closed_loop_determinism}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# The array job of experiments/slurm/ on a real single-node Slurm that the test starts and
# stops itself (test_slurm.sh); skipped (77) when not root.
add_test(NAME test_slurm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm.sh $<TARGET_FILE:ctcr-suction>
          ${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_short.yaml ${CMAKE_CURRENT_BINARY_DIR}/slurm
          ${PROJECT_SOURCE_DIR})
ctcr_scaled_timeout(_timeout_test_slurm 900)
set_tests_properties(test_slurm PROPERTIES LABELS e2e TIMEOUT ${_timeout_test_slurm}
  SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# The JSON Schemas of experiments/schemas/ against a real run's record, summary.json and
# frames manifest, and the fake results' records (Debian's python3-jsonschema).
add_test(NAME test_schemas
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_schemas.py
          ${PROJECT_SOURCE_DIR}/experiments/schemas $<TARGET_FILE:ctcr-suction>
          ${CMAKE_CURRENT_SOURCE_DIR}/data/e2e_short.yaml ${CMAKE_CURRENT_BINARY_DIR}/schemas_run
          ${_nb_dir})
ctcr_scaled_timeout(_timeout_test_schemas 600)
set_tests_properties(test_schemas PROPERTIES LABELS e2e TIMEOUT ${_timeout_test_schemas}
  FIXTURES_REQUIRED fake_results FIXTURES_SETUP frames_run WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# The notebook executed on that real `run --frames` directory.
add_test(NAME test_export_notebook_frames
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_export_notebook.py --frames-run
          ${PROJECT_SOURCE_DIR}/notebooks_export/export_notebook.py ${CMAKE_CURRENT_BINARY_DIR}/schemas_run)
ctcr_scaled_timeout(_timeout_test_export_notebook_frames 240)
set_tests_properties(test_export_notebook_frames PROPERTIES LABELS e2e
  TIMEOUT ${_timeout_test_export_notebook_frames} FIXTURES_REQUIRED frames_run)
