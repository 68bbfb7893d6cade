# Quality tests (issue 7, docs/quality.md):
# - facet_quality_unit_tests (label unit): facet-eval's measures on made-up images and trajectories;
# - quality_e2e_chain (label e2e): a small synthetic corpus -> facet-export --hold-out -> facet-eval
#   (run_quality_e2e.sh), the fixture of
# - facet_quality_e2e_checks (label e2e): QualityChain.* (the chain is sound) and QualityTargets.*
#   (the issue's targets on that corpus), printing the scores.
if(NOT TARGET facet::eval)
  return()
endif()
find_package(nlohmann_json REQUIRED)
add_executable(facet_quality_unit_tests test_image_metrics.cpp test_baselines.cpp)
target_link_libraries(facet_quality_unit_tests PRIVATE facet::eval GTest::gtest_main)
facet_set_warnings(facet_quality_unit_tests)
gtest_discover_tests(facet_quality_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

if(TARGET facet-corpus AND TARGET facet-export)
  set(quality_work ${CMAKE_CURRENT_BINARY_DIR}/e2e)
  add_test(NAME quality_e2e_chain
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_quality_e2e.sh $<TARGET_FILE:facet-corpus>
                   $<TARGET_FILE:facet-export> $<TARGET_FILE:facet-eval> ${quality_work})
  set_tests_properties(quality_e2e_chain PROPERTIES LABELS e2e TIMEOUT 900 FIXTURES_SETUP quality_report)
  add_executable(facet_quality_e2e_checks check_quality_report.cpp)
  target_link_libraries(facet_quality_e2e_checks PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
  facet_set_warnings(facet_quality_e2e_checks)
  gtest_discover_tests(facet_quality_e2e_checks DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS e2e FIXTURES_REQUIRED quality_report
                                  ENVIRONMENT FACET_QUALITY_REPORT=${quality_work}/report.json)
  # A subject scored against another subject's corpus (the golden asset's 160x120 frames against
  # the chain's 640x480 corpus) is refused; it used to score a few dB without a word.
  add_test(NAME quality_eval_refuses_another_corpus
           COMMAND facet-eval ${FACET_TEST_DATA_DIR}/golden/facet_golden_v1.glb ${quality_work}/corpus --held-out 1)
  set_tests_properties(quality_eval_refuses_another_corpus PROPERTIES LABELS e2e FIXTURES_REQUIRED quality_report
                       PASS_REGULAR_EXPRESSION "frames in view 0, the corpus .* has 640x480: not the subject's corpus")
endif()
