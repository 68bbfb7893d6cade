# facet::text — optional text front-end (espeak-ng): text -> timed phonemes + speech audio.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ESPEAK_NG espeak-ng)
endif()
if(NOT ESPEAK_NG_FOUND)
  message(STATUS "facet::text disabled: espeak-ng (pkg-config espeak-ng) not found")
  return()
endif()
add_library(facet_text src/text.cpp)
add_library(facet::text ALIAS facet_text)
set_target_properties(facet_text PROPERTIES EXPORT_NAME text OUTPUT_NAME facet_text)
target_include_directories(facet_text PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# espeak-ng by its library path, not the PkgConfig:: imported target, so the installed export set
# needs no pkg-config lookup in facetConfig.cmake.
target_include_directories(facet_text PRIVATE ${ESPEAK_NG_INCLUDE_DIRS})
target_link_libraries(facet_text PUBLIC facet::sdk PRIVATE ${ESPEAK_NG_LINK_LIBRARIES})
facet_set_warnings(facet_text)
install(TARGETS facet_text EXPORT facetTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
