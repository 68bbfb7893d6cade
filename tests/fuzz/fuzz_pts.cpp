// libFuzzer harness for the iBUG .pts parser of the corpus reader (facet::exporter::parse_pts).
// What parses is written back with write_pts (exercised, not compared: %.3f is lossy).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "facet/exporter/corpus.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  facet::exporter::FrameLandmarks lm;
  const facet::format::Error err = facet::exporter::parse_pts(text, "fuzz.pts", &lm);
  if (!err.ok()) {
    (void)err.to_string();
    return 0;
  }
  if (lm.points.size() != facet::exporter::kIbugLandmarkCount) __builtin_trap();  // the parser promises 68
  (void)facet::exporter::write_pts(lm);
  return 0;
}
