# Unit tests of the exporter steps, one file per module (label unit).
if(NOT TARGET facet::exporter)
  return()
endif()
file(GLOB facet_exporter_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(facet_exporter_tests ${facet_exporter_test_sources})
target_link_libraries(facet_exporter_tests PRIVATE facet::exporter GTest::gtest_main)
target_compile_definitions(facet_exporter_tests PRIVATE
  FACET_TEST_DATA_DIR="${FACET_TEST_DATA_DIR}")
facet_set_warnings(facet_exporter_tests)
gtest_discover_tests(facet_exporter_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
