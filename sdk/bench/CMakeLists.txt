# facet-bench: Google Benchmark figures of the runtime (issue 5 speed targets), into <build>/bin.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "facet-bench disabled: Google Benchmark not found")
  return()
endif()
add_executable(facet-bench facet_bench.cpp literal_eq15.cpp)
target_link_libraries(facet-bench PRIVATE facet::sdk facet::format benchmark::benchmark)
facet_set_warnings(facet-bench)
