add_project_test(test_config SOURCES test_config.cpp LIBS ctcr::config LABELS unit)
