# ctcr::controller -- placeholder until its sources land; see README.md here.
add_library(ctcr_controller INTERFACE)
add_library(ctcr::controller ALIAS ctcr_controller)
target_include_directories(ctcr_controller INTERFACE ${PROJECT_SOURCE_DIR})
