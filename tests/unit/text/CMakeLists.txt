# Unit tests of facet::text, the espeak-ng front-end (label: unit); only where it is built.
if(NOT TARGET facet_text)
  return()
endif()
add_executable(facet_text_tests test_text.cpp)
target_link_libraries(facet_text_tests PRIVATE facet::text GTest::gtest_main)
facet_set_warnings(facet_text_tests)
gtest_discover_tests(facet_text_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
