// facet-golden --out FILE.glb [--prototypes N] [--modes K] [--layout WxH] [--frame WxH]
//              [--grid CxR] [--seed S] [--draco]
// Writes make_synthetic_asset(options) as a .glb (atomically). Used for the committed golden
// asset (tests/golden/) and by scripts/demo until the exporter writes real assets.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "facet/format/gltf_io.h"
#include "facet/format/synthetic_asset.h"

namespace {

bool parse_pair(const char* s, uint32_t* a, uint32_t* b) {
  unsigned x = 0, y = 0;
  if (std::sscanf(s, "%ux%u", &x, &y) != 2) return false;
  *a = x;
  *b = y;
  return true;
}

int usage() {
  std::fprintf(stderr,
               "usage: facet-golden --out FILE.glb [--prototypes N] [--modes K] [--layout WxH] [--frame WxH]\n"
               "                    [--grid CxR] [--seed S] [--draco]\n");
  return 64;
}

}  // namespace

int main(int argc, char** argv) {
  facet::format::SyntheticAssetOptions opt;
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--out" && has_value) out = argv[++i];
    else if (a == "--prototypes" && has_value) opt.prototype_count = static_cast<uint32_t>(std::strtoul(argv[++i], nullptr, 10));
    else if (a == "--modes" && has_value) opt.mode_count = static_cast<uint32_t>(std::strtoul(argv[++i], nullptr, 10));
    else if (a == "--seed" && has_value) opt.seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--layout" && has_value) { if (!parse_pair(argv[++i], &opt.layout_width_px, &opt.layout_height_px)) return usage(); }
    else if (a == "--frame" && has_value) { if (!parse_pair(argv[++i], &opt.frame_width_px, &opt.frame_height_px)) return usage(); }
    else if (a == "--grid" && has_value) { if (!parse_pair(argv[++i], &opt.grid_columns, &opt.grid_rows)) return usage(); }
    else if (a == "--draco") opt.draco_rigid = true;
    else return usage();
  }
  if (out.empty()) return usage();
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
