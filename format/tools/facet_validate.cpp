// facet-validate ASSET.glb [--json]
// Reads a Facet asset, validates it and prints a report (text by default, or the JSON shape of
// the Khronos glTF-Validator with --json). Exit status: 0 valid, 1 invalid (read errors included),
// 2 the file cannot be opened or read, 64 bad usage.
#include <cstdio>
#include <cstring>
#include <string>

#include "facet/format/gltf_io.h"
#include "facet/format/validate.h"

int main(int argc, char** argv) {
  std::string path;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) json = true;
    else if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf("usage: facet-validate ASSET.glb [--json]\nexit 0 valid, 1 invalid, 2 unreadable\n");
      return 0;
    } else if (path.empty()) path = argv[i];
    else {
      std::fprintf(stderr, "facet-validate: unexpected argument '%s'\n", argv[i]);
      return 64;
    }
  }
  if (path.empty()) {
    std::fprintf(stderr, "usage: facet-validate ASSET.glb [--json]\n");
    return 64;
  }
  facet::format::Asset asset;
  const facet::format::Error err = facet::format::read_glb_file(path, &asset);
  facet::format::ValidationReport report =
      err.ok() ? facet::format::validate(asset) : facet::format::report_from_read_error(err);
  if (err.ok()) facet::format::check_declared_version(asset, &report);
  if (json) {
    std::printf("%s\n", report.to_json(path).c_str());
  } else {
    std::printf("facet-validate %s\n", path.c_str());
    if (err.ok())
      std::printf("  FACET_talking_head %u.%u, %u vertices, %u modes, %u prototypes, %zu phoneme classes\n", asset.version_major,
                  asset.version_minor, asset.shape.vertex_count, asset.shape.mode_count, asset.prototype_count,
                  asset.phonemes.class_names.size());
    std::printf("%s", report.to_text().c_str());
    std::printf("%s\n", report.valid() ? "VALID" : "INVALID");
  }
  if (err.code == facet::format::ErrorCode::kIoError) return 2;
  return report.valid() ? 0 : 1;
}
