# facet-sdk-figure: renders the picture of docs/sdk.md with the public SDK.
add_executable(facet-sdk-figure sdk_figure.cpp)
target_link_libraries(facet-sdk-figure PRIVATE facet::sdk facet::format)
facet_set_warnings(facet-sdk-figure)

# facet-frame-sweep: one hash per frame of a sweep of SynthesizeJob frames; scripts/test compares a
# build with FACET_SDK_SIMD=OFF against the main build (the portable paths give the same bytes).
add_executable(facet-frame-sweep frame_sweep.cpp)
target_link_libraries(facet-frame-sweep PRIVATE facet::sdk facet::format)
facet_set_warnings(facet-frame-sweep)

# facet-bench: Google Benchmark figures of the runtime (issue 5 speed targets), into <build>/bin.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "facet-bench disabled: Google Benchmark not found")
  return()
endif()
add_executable(facet-bench facet_bench.cpp literal_eq15.cpp)
target_link_libraries(facet-bench PRIVATE facet::sdk facet::format benchmark::benchmark)
facet_set_warnings(facet-bench)
