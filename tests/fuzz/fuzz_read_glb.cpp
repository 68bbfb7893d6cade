// libFuzzer harness for the whole asset path a game follows with a downloaded file:
// read_glb -> validate -> facet::Avatar -> evaluate one frame -> synthesize one small frame.
// None of these may crash, hang or allocate without bound on any bytes (ASan/UBSan find the rest).
//
//   cmake --preset fuzz && cmake --build --preset fuzz --target fuzz_read_glb
//   build-fuzz/bin/fuzz_read_glb -dict=tests/fuzz/dictionaries/facet_glb.dict -max_len=200000
//       -jobs=1 -max_total_time=600 /tmp/facet-glb-corpus tests/fuzz/corpus tests/golden
//
// Crashing inputs go to tests/fuzz/regressions/ (any file name); the normal test run replays
// every file there and in the seed corpus through this same function (ctest fuzz.replay).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "facet/avatar.hpp"
#include "facet/evaluate.hpp"
#include "facet/format/gltf_io.h"
#include "facet/format/validate.h"
#include "facet/synthesize.hpp"
#include "facet/workspace.hpp"

namespace {

// One frame of the avatar: the silence class mean as parameters (what the planner starts from),
// a slightly turned head, the frontal capture camera shrunk to at most 48 pixels wide.
void run_one_frame(const facet::Avatar& avatar) {
  const uint32_t K = avatar.shape_mode_count(), N = avatar.prototype_count();
  const uint32_t L = avatar.vertex_count(), M = avatar.triangle_count(), R = avatar.rigid_vertex_count();
  std::vector<float> params(K + N, 0.0f);
  const facet::Span<const float> mean = avatar.class_mean(avatar.silence_class());
  if (mean.size == params.size()) std::copy(mean.begin(), mean.end(), params.begin());
  facet::Workspace workspace(avatar);

  facet::Camera cam = avatar.capture_camera(0);
  const double s = cam.width_px > 48 ? 48.0 / cam.width_px : 1.0;
  cam.width_px = std::max<uint32_t>(1, static_cast<uint32_t>(cam.width_px * s));
  cam.height_px = std::max<uint32_t>(1, static_cast<uint32_t>(cam.height_px * s));
  cam.fx_px *= s, cam.fy_px *= s, cam.cx_px *= s, cam.cy_px *= s;

  std::vector<float> model(3 * size_t{L}), camera(3 * size_t{L}), screen(2 * size_t{L}), morph(K), tex(N),
      rigid(2 * size_t{R});
  std::vector<uint8_t> visible(M);
  facet::ViewBlend blend;
  facet::EvaluateJob ev;
  ev.avatar = &avatar;
  ev.shape = facet::Span<const float>(params.data(), K);
  ev.texture = facet::Span<const float>(params.data() + K, N);
  ev.pose = {0.2f, 0.05f, 0.0f};
  ev.camera = cam;
  ev.workspace = workspace.bytes();
  ev.model_vertices = model;
  ev.camera_vertices = camera;
  ev.screen_vertices = screen;
  ev.morph_weights = morph;
  ev.texture_weights = tex;
  ev.triangle_visible = visible;
  ev.rigid_screen_vertices = rigid;
  ev.view_blend = &blend;
  (void)ev.Run();

  std::vector<uint8_t> rgb(3 * size_t{cam.width_px} * cam.height_px);
  facet::SynthesizeJob syn;
  syn.avatar = &avatar;
  syn.shape = ev.shape;
  syn.texture = ev.texture;
  syn.pose = ev.pose;
  syn.camera = cam;
  syn.workspace = workspace.bytes();
  syn.pixels = rgb;
  syn.channels = 3;
  (void)syn.Run();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  facet::format::Asset asset;
  const facet::format::Error err = facet::format::read_glb(data, size, &asset);
  if (!err.ok()) {
    (void)err.to_string();
    return 0;
  }
  const facet::format::ValidationReport report = facet::format::validate(asset);
  (void)report.to_json();
  // What was read must also be writable (write_glb checks its own preconditions).
  std::vector<uint8_t> out;
  (void)facet::format::write_glb(asset, &out);
  if (!report.valid()) return 0;
  facet::Avatar avatar;
  if (!facet::Avatar::create(asset, &avatar).ok()) return 0;
  run_one_frame(avatar);
  return 0;
}
