# Golden assets: the committed tests/golden/facet_golden_v1.glb is what
# `facet-golden --out X` writes (make_synthetic_asset with default options). Regenerating it must
# give the same bytes, facet-validate must accept it, and a damaged copy must be rejected.
set(FACET_GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/facet_golden_v1.glb)

add_executable(facet_golden_tests test_golden.cpp)
target_link_libraries(facet_golden_tests PRIVATE facet::format GTest::gtest_main)
target_compile_definitions(facet_golden_tests PRIVATE
  FACET_GOLDEN_ASSET="${FACET_GOLDEN}"
  FACET_VALIDATE_EXE="$<TARGET_FILE:facet-validate>"
  FACET_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
facet_set_warnings(facet_golden_tests)
add_dependencies(facet_golden_tests facet-validate)
gtest_discover_tests(facet_golden_tests PROPERTIES LABELS "golden")

# The tools themselves, as the demo uses them.
add_test(NAME golden.regenerate_with_tool
  COMMAND ${CMAKE_COMMAND} -DGOLDEN_EXE=$<TARGET_FILE:facet-golden> -DEXPECTED=${FACET_GOLDEN}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/regenerated.glb -P ${CMAKE_CURRENT_SOURCE_DIR}/regenerate.cmake)
set_tests_properties(golden.regenerate_with_tool PROPERTIES LABELS "golden")
# Bad numbers are refused, not read as something else (abc used to give 1 prototype).
add_test(NAME golden.tool_refuses_bad_numbers
  COMMAND facet-golden --out ${CMAKE_CURRENT_BINARY_DIR}/never.glb --prototypes abc)
set_tests_properties(golden.tool_refuses_bad_numbers PROPERTIES LABELS "golden"
  PASS_REGULAR_EXPRESSION "--prototypes needs a whole number from 1 to 256")
add_test(NAME golden.facet_validate_accepts COMMAND facet-validate ${FACET_GOLDEN})
set_tests_properties(golden.facet_validate_accepts PROPERTIES LABELS "golden" PASS_REGULAR_EXPRESSION "VALID")
add_test(NAME golden.facet_validate_json COMMAND facet-validate ${FACET_GOLDEN} --json)
set_tests_properties(golden.facet_validate_json PROPERTIES LABELS "golden" PASS_REGULAR_EXPRESSION "\"numErrors\": 0")

# The extension's JSON schemas (docs/extensions/FACET_talking_head/schema) accept the golden asset
# and reject broken copies (python3-jsonschema; skipped when it is missing).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME golden.schema_accepts_golden
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_schema.py
            ${PROJECT_SOURCE_DIR}/docs/extensions/FACET_talking_head/schema ${FACET_GOLDEN})
  set_tests_properties(golden.schema_accepts_golden PROPERTIES LABELS "golden" SKIP_RETURN_CODE 77)
endif()
