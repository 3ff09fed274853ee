# ctcr::robot -- placeholder until its sources land; see README.md here.
add_library(ctcr_robot INTERFACE)
add_library(ctcr::robot ALIAS ctcr_robot)
target_include_directories(ctcr_robot INTERFACE ${PROJECT_SOURCE_DIR})
