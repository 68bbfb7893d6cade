# facet::synth — the synthetic talking subject (docs/corpus-format.md) and the facet-corpus tool
# (`facet-corpus check DIR`, `facet-corpus synth --out DIR ...`). Needs facet::text (espeak-ng).
if(NOT TARGET facet::text)
  message(WARNING "facet::synth and facet-corpus disabled: facet::text (espeak-ng) is not available")
  return()
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
find_package(Threads REQUIRED)
add_library(facet_synth
  src/articulation.cpp
  src/chessboard.cpp
  src/head_model.cpp
  src/rasterizer.cpp
  src/scene.cpp
  src/sentences.cpp
  src/skin_texture.cpp
  src/speech.cpp
  src/synth.cpp)
add_library(facet::synth ALIAS facet_synth)
target_include_directories(facet_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(facet_synth PUBLIC facet::corpus PRIVATE facet::text opencv_core opencv_imgcodecs Threads::Threads)
facet_set_warnings(facet_synth)

add_executable(facet-corpus tools/facet_corpus.cpp)
target_link_libraries(facet-corpus PRIVATE facet::synth facet::corpus)
facet_set_warnings(facet-corpus)
install(TARGETS facet-corpus RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# facet-synth-bench: per-image render time of the synthetic subject, stage by stage.
add_executable(facet-synth-bench tools/synth_bench.cpp)
target_include_directories(facet-synth-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(facet-synth-bench PRIVATE facet::synth opencv_core opencv_imgcodecs)
facet_set_warnings(facet-synth-bench)
