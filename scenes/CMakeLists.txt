# ctcr::scenes -- phantom geometry (SDF, mesh, fill) and scenario files.
# Eigen only in the public headers; the scenario loader links ctcr::config.
add_library(ctcr_scenes STATIC phantom.cpp mesher.cpp triangle_mesh.cpp fill.cpp scenario.cpp)
add_library(ctcr::scenes ALIAS ctcr_scenes)
target_include_directories(ctcr_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ctcr_scenes PUBLIC Eigen3::Eigen PRIVATE ctcr::config)
target_compile_definitions(ctcr_scenes PRIVATE
  CTCR_SCENES_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# scene_obj: writes a scenario's phantom mesh as OBJ for inspection.
add_executable(scene_obj tools/scene_obj.cpp)
target_link_libraries(scene_obj PRIVATE ctcr::scenes CLI11::CLI11)
