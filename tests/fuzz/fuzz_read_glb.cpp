// libFuzzer harness for the .glb reader: read_glb on arbitrary bytes, then validate() on
// whatever reads. Neither may crash, hang or allocate without bound (asan/ubsan find the rest).
//
//   cmake -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DFACET_BUILD_FUZZERS=ON
//   cmake --build build-fuzz --target fuzz_read_glb
//   build-fuzz/bin/fuzz_read_glb -max_len=200000 tests/fuzz/corpus tests/golden
//
// Crashing inputs go to tests/fuzz/regressions/ (any file name); the normal test run replays
// every file there and in the seed corpus through this same function (fuzz_replay).
#include <cstddef>
#include <cstdint>

#include "facet/format/gltf_io.h"
#include "facet/format/validate.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::format::Asset asset;
  const facet::format::Error err = facet::format::read_glb(data, size, &asset);
  if (err.ok()) {
    const facet::format::ValidationReport report = facet::format::validate(asset);
    (void)report.to_json();
    // What was read must also be writable (write_glb checks its own preconditions).
    std::vector<uint8_t> out;
    (void)facet::format::write_glb(asset, &out);
  } else {
    (void)err.to_string();
  }
  return 0;
}
