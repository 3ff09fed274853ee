cmake_minimum_required(VERSION 3.22)
project(ctcr_suction VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ProjectOptions)   # warnings, -march, SANITIZE
include(ProjectDeps)      # every third-party target, found once
include(ProjectTest)      # add_project_test(...)

enable_testing()

# Layers, bottom up. Each folder is one library target; links are PRIVATE
# unless a public header needs the type (Eigen in robot/ and fluid/).
add_subdirectory(tools/config)   # ctcr::config  (YAML <-> typed structs)
add_subdirectory(robot)          # ctcr::robot   (Eigen only)
add_subdirectory(fluid)          # ctcr::fluid   (Eigen + threads only)
add_subdirectory(scenes)         # ctcr::scenes  (Eigen only)
add_subdirectory(engine)         # ctcr::engine  (robot, fluid, scenes; Bullet, FCL, OSMesa)
add_subdirectory(controller)     # ctcr::controller (robot; OpenCV)
add_subdirectory(experiments)    # ctcr-suction runner (everything)
add_subdirectory(notebooks_export)
add_subdirectory(tests)
