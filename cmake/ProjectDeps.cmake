# Third-party dependencies, each found once and exposed as an imported target.
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)

# Bullet: flags and libraries from the same pkg-config file, so a float build
# is never mixed with double headers (that links and then corrupts the heap).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
# FCL 0.7 (Debian): pkg-config file carries its ccd/octomap dependencies.
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
# OSMesa only; libGL is never linked ahead of it.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# OpenCV from Debian's per-module packages (core, imgproc, imgcodecs), which
# ship no CMake config: find headers and libraries directly.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(_m core imgproc imgcodecs)
  find_library(OPENCV_${_m}_LIB opencv_${_m} REQUIRED)
  add_library(opencv::${_m} UNKNOWN IMPORTED)
  set_target_properties(opencv::${_m} PROPERTIES
    IMPORTED_LOCATION ${OPENCV_${_m}_LIB}
    INTERFACE_INCLUDE_DIRECTORIES ${OPENCV_INCLUDE_DIR})
endforeach()
