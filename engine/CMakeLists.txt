# ctcr::engine -- the world: Bullet bodies, fluid, robot body, FCL collision,
# suction coupling, OSMesa renderer. Sources are every .cpp under engine/
# except tools/ and bench/ (each part lives in its own small files; see README.md).
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ENGINE_SOURCES EXCLUDE REGEX "/(tools|bench)/")
if(ENGINE_SOURCES)
  add_library(ctcr_engine STATIC ${ENGINE_SOURCES})
  target_include_directories(ctcr_engine PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(ctcr_engine
    PUBLIC ctcr::robot ctcr::fluid ctcr::scenes Eigen3::Eigen
    PRIVATE PkgConfig::BULLET PkgConfig::FCL PkgConfig::OSMESA
            opencv::imgcodecs opencv::imgproc opencv::core
            nlohmann_json::nlohmann_json Threads::Threads)
else()
  add_library(ctcr_engine INTERFACE)
  target_include_directories(ctcr_engine INTERFACE ${PROJECT_SOURCE_DIR})
endif()
add_library(ctcr::engine ALIAS ctcr_engine)
# Per-part CMake fragments (tools, extra settings), one file per part.
file(GLOB ENGINE_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${ENGINE_PARTS})
  include(${part})
endforeach()
