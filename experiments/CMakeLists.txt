# experiments/: plans, runner, results, report and the `ctcr-suction` program.
#
# ctcr_experiments_core needs no simulation: the runner takes the trial as a
# function, so tests drive it with a deterministic fake. The program links
# the real trial (trial.cpp, wiring engine/ and controller/).
add_library(ctcr_experiments_core STATIC
  plan.cpp selection.cpp cost.cpp record_io.cpp results.cpp paper_table2.cpp
  progress_display.cpp runner.cpp report.cpp merge.cpp cli.cpp job_thread.cpp child_process.cpp)
add_library(ctcr::experiments_core ALIAS ctcr_experiments_core)
target_include_directories(ctcr_experiments_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctcr_experiments_core
  PUBLIC ctcr::config ctcr::scenes Threads::Threads
         Eigen3::Eigen  # trial_config.h reaches robot/engine/controller config headers
  PRIVATE nlohmann_json::nlohmann_json CLI11::CLI11)

# The build's identity in every record (runner.h, BuildIdentity): the commit, read at
# configure time (`make` configures every time), "+dirty" where tracked files differ
# from it; empty without git. Only runner.cpp sees it, so a new commit rebuilds one file.
set(CTCR_GIT_COMMIT "")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} rev-parse HEAD
                  OUTPUT_VARIABLE _commit RESULT_VARIABLE _rc ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(_rc EQUAL 0 AND _commit MATCHES "^[0-9a-f]+$")
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} status --porcelain
                            --untracked-files=no
                    OUTPUT_VARIABLE _dirty ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(CTCR_GIT_COMMIT "${_commit}")
    if(_dirty)
      string(APPEND CTCR_GIT_COMMIT "+dirty")
    endif()
  endif()
endif()
set_source_files_properties(runner.cpp PROPERTIES
  COMPILE_DEFINITIONS "CTCR_GIT_COMMIT=\"${CTCR_GIT_COMMIT}\"")

# The fault injector of `trial: faults:` (faults.h), apart from the trial so that its
# test needs no simulation.
add_library(ctcr_experiments_faults STATIC faults.cpp)
target_include_directories(ctcr_experiments_faults PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctcr_experiments_faults PUBLIC Eigen3::Eigen)

add_executable(ctcr-suction main.cpp trial.cpp trial_loop.cpp)
target_link_libraries(ctcr-suction PRIVATE ctcr_experiments_faults)
target_link_libraries(ctcr-suction PRIVATE ctcr::engine ctcr::controller)
target_link_libraries(ctcr-suction PRIVATE ctcr::experiments_core)
target_compile_definitions(ctcr-suction PRIVATE
  CTCR_NOTEBOOK_SCRIPT="${PROJECT_SOURCE_DIR}/notebooks_export/export_notebook.py")
