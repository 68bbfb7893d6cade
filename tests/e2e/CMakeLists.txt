# End-to-end tests of the exporter's tool (label e2e): a small synthetic corpus -> facet-export ->
# facet-validate -> SDK load; an export killed at several moments (issue 8); `facet-export
# calibrate` on rendered chessboards. The corpus is written once by a ctest fixture
# (e2e.synth_small_corpus) and shared by the export tests.
if(NOT TARGET facet-export OR NOT TARGET facet-validate)
  return()
endif()
find_package(nlohmann_json REQUIRED)

set(facet_e2e_dir ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${facet_e2e_dir})

function(facet_e2e_executable name)
  add_executable(${name} ${ARGN} tool_runner.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../unit/exporter
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/../unit/sdk)
  target_link_libraries(${name} PRIVATE facet::exporter facet::sdk nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FACET_EXPORT_BIN="$<TARGET_FILE:facet-export>"
    FACET_VALIDATE_BIN="$<TARGET_FILE:facet-validate>"
    FACET_E2E_DIR="${facet_e2e_dir}")
  add_dependencies(${name} facet-export facet-validate)
  facet_set_warnings(${name})
endfunction()

facet_e2e_executable(facet_e2e_calibrate_tests calibrate_tool_test.cpp)
gtest_discover_tests(facet_e2e_calibrate_tests TEST_PREFIX e2e. PROPERTIES LABELS e2e TIMEOUT 300
                     DISCOVERY_TIMEOUT 60)

facet_e2e_executable(facet_e2e_export_tests export_e2e_test.cpp interrupted_export_test.cpp)
if(TARGET facet-corpus)
  # Three short sentences: seconds to write, well under a minute to export.
  add_test(NAME e2e.synth_small_corpus
           COMMAND $<TARGET_FILE:facet-corpus> synth --out ${facet_e2e_dir}/corpus --sentences 3 --novel 0)
  set_tests_properties(e2e.synth_small_corpus PROPERTIES LABELS e2e FIXTURES_SETUP facet_e2e_corpus TIMEOUT 300)
  target_compile_definitions(facet_e2e_export_tests PRIVATE FACET_E2E_HAVE_CORPUS=1)
  gtest_discover_tests(facet_e2e_export_tests TEST_PREFIX e2e. PROPERTIES LABELS e2e
                       FIXTURES_REQUIRED facet_e2e_corpus TIMEOUT 600 DISCOVERY_TIMEOUT 60)
else()
  gtest_discover_tests(facet_e2e_export_tests TEST_PREFIX e2e. PROPERTIES LABELS e2e TIMEOUT 600
                       DISCOVERY_TIMEOUT 60)
endif()
