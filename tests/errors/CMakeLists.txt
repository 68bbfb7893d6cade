# The bad-input matrix of docs/errors.md: one constructed case per error code of the format
# library (read errors and validator issue codes) and of the SDK (Status / FacetStatus), each
# checked for its code and its message.
find_package(nlohmann_json REQUIRED)
add_executable(facet_error_matrix_tests test_error_matrix.cpp)
target_link_libraries(facet_error_matrix_tests PRIVATE facet::sdk facet::format nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(facet_error_matrix_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/format)
target_compile_definitions(facet_error_matrix_tests PRIVATE
  FACET_GOLDEN_ASSET="${PROJECT_SOURCE_DIR}/tests/golden/facet_golden_v1.glb"
  FACET_ERRORS_DOC="${PROJECT_SOURCE_DIR}/docs/errors.md"
  FACET_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
facet_set_warnings(facet_error_matrix_tests)
gtest_discover_tests(facet_error_matrix_tests PROPERTIES LABELS "unit")
