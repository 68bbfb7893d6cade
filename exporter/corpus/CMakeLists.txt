# facet::corpus — the corpus format (docs/corpus-format.md): lazy reader, checker.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
find_package(nlohmann_json REQUIRED)
add_library(facet_corpus
  src/corpus_files.cpp
  src/manifest.cpp
  src/corpus.cpp
  src/pts.cpp
  src/calibration_yml.cpp
  src/truth.cpp
  src/phoneme_symbols.cpp
  src/check.cpp)
add_library(facet::corpus ALIAS facet_corpus)
target_include_directories(facet_corpus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(facet_corpus PUBLIC facet::sdk facet::format opencv_core opencv_imgcodecs
  PRIVATE nlohmann_json::nlohmann_json)
facet_set_warnings(facet_corpus)
