// facet-sdk-figure: the picture of docs/sdk.md — one synthetic subject (format library, 32
// prototypes, 256 x 192 layouts), one moment of speech, three head poses, side by side, rendered
// with the public SDK only. Deterministic.
//
//   facet-sdk-figure docs/images/sdk-three-poses.png
#include <cstdio>
#include <cstring>
#include <vector>

#include "facet/facet.hpp"
#include "facet/format/image_codec.h"
#include "facet/format/synthetic_asset.h"

int main(int argc, char** argv) {
  if (argc != 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: facet-sdk-figure OUT.png\n"
                         "draws the SDK's three-pose figure of a synthetic asset (docs/images/sdk-three-poses.png)\n");
    return argc == 2 && (std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0) ? 0 : 2;
  }
  facet::format::SyntheticAssetOptions o;
  o.prototype_count = 32;
  o.mode_count = 11;
  o.layout_width_px = 256;
  o.layout_height_px = 192;
  o.frame_width_px = 320;
  o.frame_height_px = 320;
  o.grid_columns = 13;
  o.grid_rows = 9;
  facet::Avatar avatar;
  const facet::Error e = facet::Avatar::create(facet::format::make_synthetic_asset(o), &avatar);
  if (!e.ok()) {
    std::fprintf(stderr, "%s\n", e.message.c_str());
    return 1;
  }
  facet::Trajectory traj;
  const std::vector<facet::TimedPhoneme> phones = {{"sil", 0.0, 0.2}, {"m", 0.2, 0.3}, {"aa", 0.3, 0.6}, {"sil", 0.6, 0.8}};
  if (!facet::plan_trajectory(avatar, phones, {}, &traj).ok()) return 1;
  std::vector<float> p(avatar.parameter_count());
  traj.sample(0.45, p);   // mouth open on "aa"

  const facet::Camera cam = avatar.capture_camera(0);
  const uint32_t W = cam.width_px, H = cam.height_px, gap = 8;
  const facet::Pose poses[3] = {{0.0f, 0.0f, 0.0f}, {0.3f, 0.0f, 0.0f}, {-0.1f, -0.12f, 0.1f}};
  std::vector<uint8_t> strip(size_t{3 * W + 2 * gap} * H * 3, 255);
  std::vector<uint8_t> rgb(size_t{W} * H * 3);
  facet::Workspace ws(avatar);
  for (int i = 0; i < 3; ++i) {
    facet::SynthesizeJob job;
    job.avatar = &avatar;
    job.shape = facet::Span<const float>(p.data(), avatar.shape_mode_count());
    job.texture = facet::Span<const float>(p.data() + avatar.shape_mode_count(), avatar.prototype_count());
    job.pose = poses[i];
    job.camera = cam;
    job.workspace = ws.bytes();
    job.pixels = rgb;
    if (job.Run() != facet::Status::kOk) {
      std::fprintf(stderr, "%s\n", job.error);
      return 1;
    }
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < 3 * W; ++x)
        strip[(size_t{y} * (3 * W + 2 * gap) + i * (W + gap)) * 3 + x] = rgb[(size_t{y} * W) * 3 + x];
  }
  std::vector<uint8_t> png;
  if (!facet::format::encode_png(strip.data(), 3 * W + 2 * gap, H, 3, &png).ok()) return 1;
  std::FILE* f = std::fopen(argv[1], "wb");
  if (!f || std::fwrite(png.data(), 1, png.size(), f) != png.size() || std::fclose(f) != 0) {
    std::fprintf(stderr, "%s: cannot write\n", argv[1]);
    return 1;
  }
  std::printf("%s: %ux%u\n", argv[1], 3 * W + 2 * gap, H);
  return 0;
}
