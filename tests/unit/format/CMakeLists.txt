# Unit tests of facet::format (one file per module).
find_package(nlohmann_json REQUIRED)
add_executable(facet_format_tests
  test_gltf_io_roundtrip.cpp
  test_gltf_io_bad_input.cpp
  test_glb_file.cpp
  test_image_codec.cpp
  test_synthetic_asset.cpp
  test_validate.cpp
  test_schema_required.cpp)
target_link_libraries(facet_format_tests PRIVATE facet::format nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(facet_format_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(facet_format_tests PRIVATE
  FACET_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/docs/extensions/FACET_talking_head/schema"
  FACET_GOLDEN_ASSET="${PROJECT_SOURCE_DIR}/tests/golden/facet_golden_v1.glb")
facet_set_warnings(facet_format_tests)
gtest_discover_tests(facet_format_tests PROPERTIES LABELS "unit")
