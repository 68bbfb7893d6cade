# Unit tests of facet::sdk (label: unit). The binary replaces the global operator new to count
# allocations (alloc_counter.cpp), so the per-frame no-allocation contract is enforced here.
find_package(Eigen3 REQUIRED NO_MODULE)
add_executable(facet_sdk_tests
  alloc_counter.cpp
  test_avatar.cpp
  test_alignment.cpp
  test_trajectory.cpp
  test_dominance.cpp
  test_shape_texture.cpp
  test_evaluate.cpp
  test_synthesize.cpp
  test_c_api.cpp
  test_mirror.cpp
  test_threads.cpp
  test_no_allocation.cpp)
target_link_libraries(facet_sdk_tests PRIVATE facet::sdk facet::format GTest::gtest_main Eigen3::Eigen)
target_compile_definitions(facet_sdk_tests PRIVATE FACET_TEST_DATA_DIR="${FACET_TEST_DATA_DIR}")
facet_set_warnings(facet_sdk_tests)
gtest_discover_tests(facet_sdk_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
