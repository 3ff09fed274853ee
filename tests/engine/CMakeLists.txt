# One CMake fragment per engine part (collision.cmake, render.cmake, world.cmake, ...).
file(GLOB ENGINE_TEST_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${ENGINE_TEST_PARTS})
  include(${part})
endforeach()
