# Quality tests (issue 7, docs/quality.md):
# - facet_quality_unit_tests (label unit): facet-eval's measures on made-up images and trajectories;
# - quality_e2e (label e2e): a small synthetic corpus -> facet-export --hold-out -> facet-eval,
#   asserting the issue's targets and printing the scores (run_quality_e2e.sh).
if(NOT TARGET facet::eval)
  return()
endif()
add_executable(facet_quality_unit_tests test_image_metrics.cpp test_baselines.cpp)
target_link_libraries(facet_quality_unit_tests PRIVATE facet::eval GTest::gtest_main)
facet_set_warnings(facet_quality_unit_tests)
gtest_discover_tests(facet_quality_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

if(TARGET facet-corpus AND TARGET facet-export)
  add_test(NAME quality_e2e
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_quality_e2e.sh $<TARGET_FILE:facet-corpus>
                   $<TARGET_FILE:facet-export> $<TARGET_FILE:facet-eval> ${CMAKE_CURRENT_BINARY_DIR}/e2e)
  set_tests_properties(quality_e2e PROPERTIES LABELS e2e TIMEOUT 600)
endif()
