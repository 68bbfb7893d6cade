# facet::eval and facet-eval — quality against the ground truth of a synthetic corpus (issue 7,
# docs/quality.md). Uses the exporter's fitting step (facet::exporter), the corpus reader
# (facet::corpus) and the SDK's planner and synthesizer (facet::sdk).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
add_library(facet_eval
  src/image_metrics.cpp
  src/trajectory_baselines.cpp
  src/subject_fit.cpp
  src/evaluation.cpp
  src/report_markdown.cpp
  src/layout_render.cpp)
add_library(facet::eval ALIAS facet_eval)
target_include_directories(facet_eval PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(facet_eval
  PUBLIC facet::exporter facet::corpus facet::sdk facet::format ${OpenCV_LIBS}
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
facet_set_warnings(facet_eval)

add_executable(facet-eval tools/facet_eval.cpp)
target_link_libraries(facet-eval PRIVATE facet::eval)
facet_set_warnings(facet-eval)
install(TARGETS facet-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
