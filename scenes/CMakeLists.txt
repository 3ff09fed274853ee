# ctcr::scenes -- placeholder until its sources land; see README.md here.
add_library(ctcr_scenes INTERFACE)
add_library(ctcr::scenes ALIAS ctcr_scenes)
target_include_directories(ctcr_scenes INTERFACE ${PROJECT_SOURCE_DIR})
