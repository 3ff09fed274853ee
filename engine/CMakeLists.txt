# ctcr::engine -- placeholder until its sources land; see README.md here.
add_library(ctcr_engine INTERFACE)
add_library(ctcr::engine ALIAS ctcr_engine)
target_include_directories(ctcr_engine INTERFACE ${PROJECT_SOURCE_DIR})
