# ctcr::config -- YAML <-> typed configuration structs (yaml-cpp stays private).
add_library(ctcr_config STATIC yaml.cpp)
add_library(ctcr::config ALIAS ctcr_config)
target_include_directories(ctcr_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctcr_config PRIVATE yaml-cpp)
