# ctcr::fluid -- placeholder until its sources land; see README.md here.
add_library(ctcr_fluid INTERFACE)
add_library(ctcr::fluid ALIAS ctcr_fluid)
target_include_directories(ctcr_fluid INTERFACE ${PROJECT_SOURCE_DIR})
