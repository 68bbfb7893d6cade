// facet-golden --out FILE.glb [--prototypes N] [--modes K] [--layout WxH] [--frame WxH]
//              [--grid CxR] [--seed S] [--draco]
// Writes make_synthetic_asset(options) as a .glb (atomically). Used for the committed golden
// asset (tests/golden/) and by scripts/demo until the exporter writes real assets.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "facet/format/gltf_io.h"
#include "facet/format/number_text.h"
#include "facet/format/synthetic_asset.h"

namespace {

using facet::format::parse_whole_number;

// "WxH" with both in [lo, hi].
bool parse_pair(const char* s, uint32_t lo, uint32_t hi, uint32_t* a, uint32_t* b) {
  const char* x = std::strchr(s, 'x');
  if (!x) return false;
  const std::string first(s, x);
  uint64_t u = 0, v = 0;
  if (!parse_whole_number(first.c_str(), lo, hi, &u) || !parse_whole_number(x + 1, lo, hi, &v)) return false;
  *a = static_cast<uint32_t>(u);
  *b = static_cast<uint32_t>(v);
  return true;
}

int usage(const std::string& problem = {}) {
  if (!problem.empty()) std::fprintf(stderr, "facet-golden: %s\n", problem.c_str());
  std::fprintf(stderr,
               "usage: facet-golden --out FILE.glb [--prototypes N] [--modes K] [--layout WxH] [--frame WxH]\n"
               "                    [--grid CxR] [--seed S] [--draco]\n"
               "defaults: 4 prototypes (1..256), 3 modes (1..64), layout 64x48 (8..4096), frame 160x120\n"
               "(16..8192), grid 9x7 (2..256), seed 1\n");
  return 64;
}

}  // namespace

int main(int argc, char** argv) {
  facet::format::SyntheticAssetOptions opt;
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    uint64_t n = 0;
    if (a == "--out" && has_value) {
      out = argv[++i];
    } else if (a == "--prototypes" && has_value) {
      if (!parse_whole_number(argv[++i], 1, 256, &n)) return usage("--prototypes needs a whole number from 1 to 256");
      opt.prototype_count = static_cast<uint32_t>(n);
    } else if (a == "--modes" && has_value) {
      if (!parse_whole_number(argv[++i], 1, 64, &n)) return usage("--modes needs a whole number from 1 to 64");
      opt.mode_count = static_cast<uint32_t>(n);
    } else if (a == "--seed" && has_value) {
      if (!parse_whole_number(argv[++i], 0, UINT64_MAX / 10, &n)) return usage("--seed needs a whole number");
      opt.seed = n;
    } else if (a == "--layout" && has_value) {
      if (!parse_pair(argv[++i], 8, 4096, &opt.layout_width_px, &opt.layout_height_px))
        return usage("--layout needs WxH, each from 8 to 4096");
    } else if (a == "--frame" && has_value) {
      if (!parse_pair(argv[++i], 16, 8192, &opt.frame_width_px, &opt.frame_height_px))
        return usage("--frame needs WxH, each from 16 to 8192");
    } else if (a == "--grid" && has_value) {
      if (!parse_pair(argv[++i], 2, 256, &opt.grid_columns, &opt.grid_rows)) return usage("--grid needs CxR, each from 2 to 256");
    } else if (a == "--draco") {
      opt.draco_rigid = true;
    } else {
      const bool takes_value = a == "--out" || a == "--prototypes" || a == "--modes" || a == "--seed" || a == "--layout" ||
                               a == "--frame" || a == "--grid";
      return usage(takes_value ? a + " needs a value" : "unknown argument '" + a + "'");
    }
  }
  if (out.empty()) return usage("no --out FILE.glb given");
  const facet::format::Asset asset = facet::format::make_synthetic_asset(opt);
  const facet::format::Error err = facet::format::write_glb_file(asset, out);
  if (!err.ok()) {
    std::fprintf(stderr, "facet-golden: %s\n", err.to_string().c_str());
    return 1;
  }
  std::printf("facet-golden: wrote %s (%u prototypes, %u modes, %u vertices)\n", out.c_str(), asset.prototype_count,
              asset.shape.mode_count, asset.shape.vertex_count);
  return 0;
}
