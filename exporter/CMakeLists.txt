# facet::exporter and its tools. corpus/, synth/ and eval/ (facet-eval) are self-contained
# sub-projects; eval/ may link facet::exporter, defined below (CMake resolves link targets at the end).
foreach(sub corpus synth eval)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

# The exporter library: one folder per step of the paper (see docs/exporter.md), each with its public
# header in <step>/include/facet/exporter/ and its sources beside it.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

set(FACET_EXPORTER_MODULES
  status landmarks camera_model calibration normalization texture_space pdm layout fitting
  trajectory rigid packing report)
# The pipeline reads corpora, so it needs facet::corpus (exporter/corpus).
set(FACET_EXPORTER_HAS_PIPELINE OFF)
if(TARGET facet::corpus)
  list(APPEND FACET_EXPORTER_MODULES pipeline)
  set(FACET_EXPORTER_HAS_PIPELINE ON)
else()
  message(WARNING "exporter/corpus is missing: building facet::exporter without its pipeline and tool")
endif()
set(facet_exporter_sources)
set(facet_exporter_includes)
foreach(m ${FACET_EXPORTER_MODULES})
  file(GLOB m_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/*.cpp)
  list(APPEND facet_exporter_sources ${m_sources})
  list(APPEND facet_exporter_includes $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${m}/include>)
endforeach()

add_library(facet_exporter ${facet_exporter_sources})
add_library(facet::exporter ALIAS facet_exporter)
set_target_properties(facet_exporter PROPERTIES EXPORT_NAME exporter)
target_include_directories(facet_exporter PUBLIC ${facet_exporter_includes})
target_link_libraries(facet_exporter
  PUBLIC facet::sdk facet::format ${OpenCV_LIBS}
  PUBLIC Eigen3::Eigen PRIVATE Ceres::ceres nlohmann_json::nlohmann_json Threads::Threads)
facet_set_warnings(facet_exporter)
if(NOT FACET_EXPORTER_HAS_PIPELINE)
  return()
endif()
target_link_libraries(facet_exporter PUBLIC facet::corpus)

if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/facet_export.cpp)
  return()
endif()
add_executable(facet-export tools/facet_export.cpp)
target_link_libraries(facet-export PRIVATE facet::exporter)
facet_set_warnings(facet-export)
install(TARGETS facet-export RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
