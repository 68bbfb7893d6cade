# Unit tests of the corpus reader and checker (facet::corpus), on small hand-written corpora.
if(NOT TARGET facet::corpus)
  return()
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
add_executable(facet_corpus_tests corpus_fixture.cpp reader_test.cpp check_test.cpp)
target_link_libraries(facet_corpus_tests PRIVATE facet::corpus opencv_core opencv_imgcodecs GTest::gtest_main)
facet_set_warnings(facet_corpus_tests)
gtest_discover_tests(facet_corpus_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
