# Unit tests of the synthetic subject (facet::synth): rasterizer, articulation, and small corpora
# written by synthesize_corpus, checked by the checker and read back by facet::corpus.
if(NOT TARGET facet::synth)
  return()
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_executable(facet_synth_tests rasterizer_test.cpp articulation_test.cpp synth_corpus_test.cpp)
# The internal headers of exporter/synth/src (rasterizer, head model, articulation).
target_include_directories(facet_synth_tests PRIVATE ${PROJECT_SOURCE_DIR}/exporter/synth/src)
target_link_libraries(facet_synth_tests PRIVATE facet::synth facet::corpus opencv_core opencv_imgproc opencv_imgcodecs
  opencv_calib3d GTest::gtest_main)
facet_set_warnings(facet_synth_tests)
gtest_discover_tests(facet_synth_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
