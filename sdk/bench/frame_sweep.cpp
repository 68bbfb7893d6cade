// facet-frame-sweep [asset.glb]: synthesizes a sweep of frames (poses between and beyond the
// capture views, a planned utterance's parameters, two output sizes, RGB and RGBA with a row
// stride, with and without background and rigid part) and prints one FNV-1a hash per frame; then
// evaluates a sweep of frame geometries (poses as far as seen from behind, so that triangles
// fold over and hide one another) and prints one hash of all of EvaluateJob's outputs per
// frame; then frames drawn with mirror_far_side (both sides of the plane of symmetry), one hash of
// the frame and its geometry each; then the hash of all of them. Without an argument it sweeps two synthetic assets: the benchmark's
// (32 prototypes, 256 x 192 layouts, 512 x 512 frames) and a small one with background frames.
//
// scripts/test runs it from the main build and from a build with FACET_SDK_SIMD=OFF and compares
// the output: the portable paths must give the same bytes as the SSE2 / AVX2 / AVX-512 kernels.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "facet/facet.hpp"
#include "bench_asset.h"
#include "facet/format/synthetic_asset.h"

namespace {

uint64_t fnv1a(const uint8_t* p, size_t n, uint64_t h = 1469598103934665603ull) {
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// Prints one hash of EvaluateJob's outputs per pose of the evaluate sweep; false if one fails.
bool evaluate_sweep(const std::string& name, const facet::Avatar& avatar, const facet::Trajectory& trajectory,
                    uint64_t* all) {
  std::vector<float> params(avatar.parameter_count());
  facet::Workspace ws(avatar);
  const size_t L = avatar.vertex_count();
  std::vector<float> model(3 * L), cam(3 * L), screen(2 * L), morph(avatar.shape_mode_count());
  std::vector<float> texture(avatar.prototype_count()), rigid(2 * size_t{avatar.rigid_vertex_count()});
  std::vector<uint8_t> visible(avatar.triangle_count());
  const float yaws[] = {-2.6f, -1.5f, -1.2f, -0.9f, -0.5f, 0.0f, 0.4f, 1.1f, 1.6f, 3.1f};
  for (double t = 0.1; t < 1.3; t += 0.25) {
    trajectory.sample(t, params);
    for (const float yaw : yaws)
      for (uint32_t view = 0; view < 2; ++view)
        for (int pitch = -1; pitch <= 1; ++pitch) {
          facet::EvaluateJob job;
          job.avatar = &avatar;
          job.shape = facet::Span<const float>(params.data(), avatar.shape_mode_count());
          job.texture = facet::Span<const float>(params.data() + avatar.shape_mode_count(), avatar.prototype_count());
          job.pose = {yaw, 0.35f * static_cast<float>(pitch), -0.05f * static_cast<float>(pitch)};
          job.camera = avatar.capture_camera(view);
          job.workspace = ws.bytes();
          job.model_vertices = model;
          job.camera_vertices = cam;
          job.screen_vertices = screen;
          job.morph_weights = morph;
          job.texture_weights = texture;
          job.rigid_screen_vertices = rigid;
          job.triangle_visible = visible;
          facet::ViewBlend blend;
          job.view_blend = &blend;
          if (job.Run() != facet::Status::kOk) {
            std::fprintf(stderr, "%s: evaluate: %s\n", name.c_str(), job.error);
            return false;
          }
          auto bytes = [](const auto& v) { return reinterpret_cast<const uint8_t*>(v.data()); };
          uint64_t h = fnv1a(bytes(model), model.size() * sizeof(float));
          h = fnv1a(bytes(cam), cam.size() * sizeof(float), h);
          h = fnv1a(bytes(screen), screen.size() * sizeof(float), h);
          h = fnv1a(bytes(morph), morph.size() * sizeof(float), h);
          h = fnv1a(bytes(texture), texture.size() * sizeof(float), h);
          h = fnv1a(bytes(rigid), rigid.size() * sizeof(float), h);
          h = fnv1a(visible.data(), visible.size(), h);
          h = fnv1a(reinterpret_cast<const uint8_t*>(blend.rho), sizeof blend.rho, h);
          *all = fnv1a(reinterpret_cast<const uint8_t*>(&h), sizeof h, *all);
          size_t shown = 0;
          for (const uint8_t v : visible) shown += v;
          std::printf("%s evaluate t %.2f yaw %+.2f view %u pitch %+d: %zu of %zu triangles visible: %016llx\n",
                      name.c_str(), t, yaw, view, pitch, shown, visible.size(), static_cast<unsigned long long>(h));
        }
  }
  return true;
}

// Frames with mirror_far_side (poses on both sides of the plane of symmetry, both capture cameras):
// one hash of the synthesized frame and of all of EvaluateJob's outputs per frame.
bool mirror_sweep(const std::string& name, const facet::Avatar& avatar, const facet::Trajectory& trajectory,
                  uint64_t* all) {
  std::vector<float> params(avatar.parameter_count());
  facet::Workspace ws(avatar);
  const size_t L = avatar.vertex_count();
  std::vector<float> cam_xyz(3 * L), screen(2 * L), rigid(2 * size_t{avatar.rigid_vertex_count()});
  std::vector<uint8_t> visible(avatar.triangle_count());
  // 0.5 with a threshold of 0.2 rad (mirrored under camera 0), the others with the default.
  const float yaws[] = {-0.5f, 0.15f, 0.5f, 0.9f, 1.3f};
  for (double t = 0.35; t < 1.3; t += 0.5) {
    trajectory.sample(t, params);
    for (const float yaw : yaws)
      for (uint32_t view = 0; view < 2; ++view) {
        const facet::Camera cam = avatar.capture_camera(view);
        const facet::Span<const float> shape(params.data(), avatar.shape_mode_count());
        const facet::Span<const float> texture(params.data() + avatar.shape_mode_count(), avatar.prototype_count());
        const facet::Pose pose{yaw, 0.05f, 0.0f};
        std::vector<uint8_t> px(size_t{cam.width_px} * cam.height_px * 3);
        // The inputs both jobs share, mirroring on.
        const auto inputs = [&](auto* j) {
          j->avatar = &avatar;
          j->shape = shape;
          j->texture = texture;
          j->pose = pose;
          j->camera = cam;
          j->workspace = ws.bytes();
          j->mirror_far_side = true;
          j->mirror_beyond_rad = yaw == 0.5f ? 0.2f : facet::kMirrorBeyondRad;
        };
        facet::SynthesizeJob job;
        inputs(&job);
        job.pixels = px;
        facet::ViewBlend blend;
        job.view_blend = &blend;
        facet::EvaluateJob ev;
        inputs(&ev);
        ev.camera_vertices = cam_xyz;
        ev.screen_vertices = screen;
        ev.rigid_screen_vertices = rigid;
        ev.triangle_visible = visible;
        if (job.Run() != facet::Status::kOk || ev.Run() != facet::Status::kOk) {
          std::fprintf(stderr, "%s: mirrored frame: %s%s\n", name.c_str(), job.error, ev.error);
          return false;
        }
        auto bytes = [](const auto& v) { return reinterpret_cast<const uint8_t*>(v.data()); };
        uint64_t h = fnv1a(px.data(), px.size());
        h = fnv1a(bytes(cam_xyz), cam_xyz.size() * sizeof(float), h);
        h = fnv1a(bytes(screen), screen.size() * sizeof(float), h);
        h = fnv1a(bytes(rigid), rigid.size() * sizeof(float), h);
        h = fnv1a(visible.data(), visible.size(), h);
        h = fnv1a(reinterpret_cast<const uint8_t*>(blend.rho), sizeof blend.rho, h);
        *all = fnv1a(reinterpret_cast<const uint8_t*>(&h), sizeof h, *all);
        std::printf("%s mirror t %.2f yaw %+.2f view %u: mirrored %d rho %.3f: %016llx\n", name.c_str(), t, yaw, view,
                    blend.mirrored ? 1 : 0, blend.rho[1], static_cast<unsigned long long>(h));
      }
  }
  return true;
}

// Prints the sweep's hashes for one avatar; returns false if a frame fails.
bool sweep(const std::string& name, const facet::Avatar& avatar, uint64_t* all) {
  const std::vector<facet::TimedPhoneme> phonemes = {{"sil", 0.0, 0.2}, {"m", 0.2, 0.3}, {"a", 0.3, 0.5},
                                                     {"i:", 0.5, 0.7}, {"f", 0.7, 0.8}, {"u:", 0.8, 1.0},
                                                     {"sil", 1.0, 1.3}};
  facet::Trajectory trajectory;
  const facet::Error e = facet::plan_trajectory(avatar, phonemes, {}, &trajectory);
  if (!e.ok()) {
    std::fprintf(stderr, "%s: plan: %s\n", name.c_str(), e.message.c_str());
    return false;
  }
  std::vector<float> params(avatar.parameter_count());
  facet::Workspace ws(avatar);
  const float yaws[] = {-0.9f, -0.6f, -0.4f, -0.25f, 0.0f, 0.3f};
  const uint32_t sizes[][2] = {{512, 512}, {301, 177}};
  for (double t = 0.1; t < 1.3; t += 0.25) {
    trajectory.sample(t, params);
    for (const float yaw : yaws)
      for (const auto& size : sizes)
        for (uint32_t channels = 3; channels <= 4; ++channels)
          for (int mode = 0; mode < 3; ++mode) {
            facet::Camera cam = avatar.capture_camera(0);
            const double sx = double(size[0]) / cam.width_px, sy = double(size[1]) / cam.height_px;
            cam.fx_px *= sx, cam.cx_px *= sx, cam.fy_px *= sy, cam.cy_px *= sy;
            cam.width_px = size[0], cam.height_px = size[1];
            const size_t stride = size_t{size[0]} * channels + (channels == 4 ? 12 : 0);
            std::vector<uint8_t> px((size[1] - 1) * stride + size_t{size[0]} * channels, 77);
            facet::SynthesizeJob job;
            job.avatar = &avatar;
            job.shape = facet::Span<const float>(params.data(), avatar.shape_mode_count());
            job.texture = facet::Span<const float>(params.data() + avatar.shape_mode_count(), avatar.prototype_count());
            job.pose = {yaw, 0.04f * static_cast<float>(mode - 1), 0.02f};
            job.camera = cam;
            job.workspace = ws.bytes();
            job.pixels = px;
            job.channels = channels;
            job.row_stride_bytes = stride;
            job.draw_background = mode != 1;
            job.draw_rigid = mode != 2;
            if (job.Run() != facet::Status::kOk) {
              std::fprintf(stderr, "%s: synthesize: %s\n", name.c_str(), job.error);
              return false;
            }
            const uint64_t h = fnv1a(px.data(), px.size());
            *all = fnv1a(reinterpret_cast<const uint8_t*>(&h), sizeof h, *all);
            std::printf("%s t %.2f yaw %+.2f %ux%u x%u mode %d: %016llx\n", name.c_str(), t, yaw, size[0], size[1],
                        channels, mode, static_cast<unsigned long long>(h));
          }
  }
  return evaluate_sweep(name, avatar, trajectory, all) && mirror_sweep(name, avatar, trajectory, all);
}

}  // namespace

int main(int argc, char** argv) {
  uint64_t all = 1469598103934665603ull;
  if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
    std::fprintf(stderr, "usage: facet-frame-sweep [SUBJECT.glb]\n"
                         "prints a hash line per frame and geometry of the sweep (a built-in set of synthetic\n"
                         "assets without SUBJECT.glb)\n");
    return argc == 2 && (std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0) ? 0 : 2;
  }
  if (argc > 1) {
    facet::Avatar avatar;
    const facet::Error e = facet::Avatar::load_file(argv[1], &avatar);
    if (!e.ok()) {
      std::fprintf(stderr, "facet-frame-sweep: %s\n", e.message.c_str());   // the message names the path
      return 1;
    }
    if (!sweep(argv[1], avatar, &all)) return 1;
  } else {
    const facet::format::SyntheticAssetOptions bench = facet_bench::benchmark_asset_options();
    facet::format::SyntheticAssetOptions small;
    small.prototype_count = 6;
    small.mode_count = 4;
    small.layout_width_px = 96;
    small.layout_height_px = 72;
    small.frame_width_px = 200;
    small.frame_height_px = 160;
    small.background_frames = true;
    const std::pair<const char*, facet::format::SyntheticAssetOptions> assets[] = {{"bench", bench}, {"small", small}};
    for (const auto& [name, options] : assets) {
      facet::Avatar avatar;
      const facet::Error e = facet::Avatar::create(facet::format::make_synthetic_asset(options), &avatar);
      if (!e.ok()) {
        std::fprintf(stderr, "%s: %s\n", name, e.message.c_str());
        return 1;
      }
      if (!sweep(name, avatar, &all)) return 1;
    }
  }
  std::printf("all frames: %016llx\n", static_cast<unsigned long long>(all));
  return 0;
}
