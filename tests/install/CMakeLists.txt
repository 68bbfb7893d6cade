# Install test (label consumer): `cmake --install` of this build into a prefix inside the build
# tree, then a tiny consumer project (consumer/) is configured and built against that prefix with
# find_package(facet), run on an asset, and its three PNG frames are checked to exist and differ.
# Needs the whole build (every installed target) to be built, as ./scripts/test does.
set(FACET_INSTALL_TEST_ASSET ${PROJECT_SOURCE_DIR}/tests/golden/facet_golden_v1.glb)
set(FACET_INSTALL_TEST_DEMO_ASSET ${PROJECT_SOURCE_DIR}/demo-out/subject.glb)
if(TARGET facet::text)
  set(FACET_INSTALL_TEST_EXPECT_TEXT ON)
else()
  set(FACET_INSTALL_TEST_EXPECT_TEXT OFF)
endif()
add_test(NAME install.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DFACET_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DGOLDEN_ASSET=${FACET_INSTALL_TEST_ASSET}
    -DDEMO_ASSET=${FACET_INSTALL_TEST_DEMO_ASSET}
    -DEXPECT_TEXT=${FACET_INSTALL_TEST_EXPECT_TEXT}
    -DCONFIG=$<CONFIG>
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(install.find_package_consumer PROPERTIES LABELS consumer TIMEOUT 600)
