# One folder per library, mirroring the sources; each holds test_<unit>.cpp files.
foreach(dir config layering robot fluid scenes engine controller experiments fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
