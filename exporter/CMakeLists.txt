# facet::exporter and its tools. corpus/ and synth/ are self-contained sub-projects.
foreach(sub corpus synth)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lib.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/lib.cmake)
endif()
