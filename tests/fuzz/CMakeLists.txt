# Fuzzing of the .glb reader.
#  - FACET_BUILD_FUZZERS=ON (clang): fuzz_read_glb, a libFuzzer binary (with ASan + UBSan).
#  - FACET_BUILD_TESTS=ON: fuzz_replay runs regressions/ (crashers found by fuzzing, kept
#    forever), corpus/ (seeds) and the golden assets through the same harness, as a ctest.
set(FACET_FUZZ_INPUTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions ${CMAKE_CURRENT_SOURCE_DIR}/corpus
    ${FACET_TEST_DATA_DIR}/golden/facet_golden_v1.glb)
if(FACET_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FACET_BUILD_FUZZERS needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_executable(fuzz_read_glb fuzz_read_glb.cpp)
  target_link_libraries(fuzz_read_glb PRIVATE facet::format)
  target_compile_options(fuzz_read_glb PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_read_glb PRIVATE -fsanitize=fuzzer,address,undefined)
  facet_set_warnings(fuzz_read_glb)
endif()
if(FACET_BUILD_TESTS)
  add_executable(fuzz_replay fuzz_read_glb.cpp fuzz_replay_main.cpp)
  target_link_libraries(fuzz_replay PRIVATE facet::format)
  facet_set_warnings(fuzz_replay)
  add_test(NAME fuzz.replay COMMAND fuzz_replay ${FACET_FUZZ_INPUTS})
  set_tests_properties(fuzz.replay PROPERTIES LABELS "unit;fuzz")
endif()
