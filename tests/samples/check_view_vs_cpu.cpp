// facet-view's headless screenshot against the SDK's CPU synthesizer (facet::SynthesizeJob) at
// the same parameters, pose and camera: the GPU path (morph targets in the vertex shader, texture
// arrays blended in the fragment shader, rigid part, background) must give the CPU's picture.
//
// For each case the viewer renders with --params (K shape coefficients, N texture weights) and
// --yaw/--pitch; the CPU renders the same frame. Measured over the face (the pixels the CPU's
// non-rigid part covers) and over the whole image: PSNR and mean absolute difference. Then two
// negative controls show that the threshold catches real mistakes: the viewer given a wrong
// texture-weight vector (wrong blend) and a wrong shape vector (wrong mesh) must fail it.
//
//   check_view_vs_cpu FACET_VIEW SUBJECT.glb OUT_DIR CONTEXT(glfw|egl)
//   (under xvfb-run -a for glfw)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "facet/facet.hpp"
#include "facet/format/image_codec.h"

namespace {

int g_failures = 0;

void expect(bool ok, const std::string& what) {
  std::fprintf(ok ? stdout : stderr, "%s: %s\n", ok ? "ok" : "FAIL", what.c_str());
  if (!ok) ++g_failures;
}

// The agreement a correct GPU path reaches: pixel-level differences come only from rounding
// (the CPU quantizes weights to 1/256 and blends in 8 bits before sampling, the GPU blends
// filtered floats) and from pixels on triangle edges. Measured with Mesa llvmpipe on the
// 32-prototype synthetic subject: face 55-57 dB, mean |diff| 0.13-0.20; the wrong blend and the
// wrong mesh give 26-32 dB, mean |diff| 4.4-6.3, so the bounds sit well between the two.
constexpr double kMinFacePsnrDb = 45.0;
constexpr double kMaxFaceMeanAbs = 0.6;     // 8-bit levels per channel
constexpr double kMinImagePsnrDb = 48.0;

struct Case {
  std::string name;
  float yaw_deg, pitch_deg;
  bool mirror = false;   // facet-view --mirror, SynthesizeJob::mirror_far_side
};

bool read_png(const std::string& path, uint32_t w, uint32_t h, std::vector<uint8_t>* rgb) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  facet::format::Image img;
  img.encoded.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  uint32_t fw = 0, fh = 0, fc = 0;
  if (!facet::format::probe_image(img.encoded.data(), img.encoded.size(), &fw, &fh, &fc).ok()) return false;
  if (fw != w || fh != h) {
    std::fprintf(stderr, "%s is %ux%u, expected %ux%u\n", path.c_str(), fw, fh, w, h);
    return false;
  }
  img.mime_type = "image/png";
  img.width_px = w;
  img.height_px = h;
  img.channels = 3;
  return facet::format::decode_image(img, rgb).ok();
}

struct Agreement {
  double face_psnr_db, face_mean_abs, image_psnr_db, image_mean_abs;
  uint32_t face_pixels;
};

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

double psnr(double sq, double n) { return sq <= 0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / (sq / n)); }

Agreement compare(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, const std::vector<uint8_t>& face_rgba) {
  double fsq = 0, fab = 0, isq = 0, iab = 0;
  uint32_t fn = 0;
  const size_t pixels = a.size() / 3;
  for (size_t p = 0; p < pixels; ++p) {
    const bool face = face_rgba[4 * p + 3] == 255;
    fn += face;
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<double>(a[3 * p + c]) - b[3 * p + c];
      isq += d * d, iab += std::fabs(d);
      if (face) fsq += d * d, fab += std::fabs(d);
    }
  }
  return {psnr(fsq, 3.0 * fn), fab / (3.0 * std::max(fn, 1u)), psnr(isq, 3.0 * pixels), iab / (3.0 * pixels), fn};
}

std::string params_file(const std::string& dir, const std::string& name, const std::vector<float>& p) {
  const std::string path = dir + "/" + name + ".params";
  std::ofstream out(path);
  out << "# shape coefficients, then texture weights\n";
  for (float v : p) out << v << "\n";
  return path;
}

bool run_viewer(const std::string& viewer, const std::string& asset, const std::string& params, const Case& c,
                const std::string& context, const std::string& png) {
  const std::string cmd = "'" + viewer + "' '" + asset + "' --params '" + params + "' --yaw " + std::to_string(c.yaw_deg) +
                          " --pitch " + std::to_string(c.pitch_deg) + (c.mirror ? " --mirror" : "") +
                          " --size 320x240 --frames 3 --context " + context +
                          " --screenshot '" + png + "'";
  std::printf("$ %s\n", cmd.c_str());
  std::fflush(stdout);
  return std::system(cmd.c_str()) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: check_view_vs_cpu FACET_VIEW SUBJECT.glb OUT_DIR glfw|egl\n");
    return 2;
  }
  const std::string viewer = argv[1], asset_path = argv[2], dir = argv[3], context = argv[4];
  facet::Avatar avatar;
  const facet::Error err = facet::Avatar::load_file(asset_path, &avatar);
  if (!err.ok()) {
    std::fprintf(stderr, "cannot load %s: %s\n", asset_path.c_str(), err.message.c_str());
    return 1;
  }
  const uint32_t K = avatar.shape_mode_count(), N = avatar.prototype_count();
  if (N < 4 || K < 1) {
    std::fprintf(stderr, "the subject needs >= 4 prototypes and >= 1 shape mode\n");
    return 1;
  }

  // A frame away from every prototype: a non-trivial shape and a blend of three prototypes.
  std::vector<float> good(size_t{K} + N, 0.0f);
  for (uint32_t k = 0; k < K; ++k) good[k] = (k % 2 ? -1.0f : 1.0f) * (1.5f - 0.15f * static_cast<float>(k));
  good[K + 1] = 0.5f, good[K + N / 2] = 0.3f, good[K + N - 1] = 0.2f;
  // Wrong blend: the same shape with the texture weights moved to other prototypes.
  std::vector<float> wrong_blend = good;
  std::fill(wrong_blend.begin() + K, wrong_blend.end(), 0.0f);
  wrong_blend[K + 2] = 0.5f, wrong_blend[K + N / 2 + 1] = 0.3f, wrong_blend[K + N - 2] = 0.2f;
  // Wrong mesh: the same blend with the shape coefficients negated.
  std::vector<float> wrong_mesh = good;
  for (uint32_t k = 0; k < K; ++k) wrong_mesh[k] = -good[k];

  const facet::Camera cam = [&] {
    facet::Camera c = avatar.capture_camera(0);
    const double sx = 320.0 / c.width_px, sy = 240.0 / c.height_px;
    c.fx_px *= sx, c.cx_px *= sx, c.fy_px *= sy, c.cy_px *= sy;
    c.width_px = 320, c.height_px = 240;
    return c;
  }();
  facet::Workspace ws(avatar);
  auto cpu = [&](const std::vector<float>& p, const Case& c, bool everything, uint32_t channels, std::vector<uint8_t>* px) {
    facet::SynthesizeJob job;
    job.avatar = &avatar;
    job.shape = facet::Span<const float>(p.data(), K);
    job.texture = facet::Span<const float>(p.data() + K, N);
    const float r = 3.14159265358979323846f / 180.0f;
    job.pose = {c.yaw_deg * r, c.pitch_deg * r, 0.0f};
    job.camera = cam;
    job.workspace = ws.bytes();
    job.draw_background = everything;
    job.draw_rigid = everything;
    job.mirror_far_side = c.mirror;
    px->assign(size_t{channels} * cam.width_px * cam.height_px, 0);
    job.pixels = *px;
    job.channels = channels;
    return job.Run() == facet::Status::kOk;
  };

  // "far_side": turned to the side the capture views never saw, drawn mirrored by both (--mirror).
  const std::vector<Case> cases = {
      {"front", 0.0f, 0.0f}, {"turned", -25.0f, -6.0f}, {"far_side", 50.0f, 4.0f, true}};
  for (const Case& c : cases) {
    if (c.mirror) {
      const float r = 3.14159265358979323846f / 180.0f;
      expect(facet::compute_view_blend(avatar, cam, {c.yaw_deg * r, c.pitch_deg * r, 0.0f}, true).mirrored == 1,
             c.name + ": the pose is past the mirroring threshold (the frames compared are mirrored)");
    }
    std::vector<uint8_t> ref, face;
    expect(cpu(good, c, true, 3, &ref), c.name + ": CPU synthesis runs");
    expect(cpu(good, c, false, 4, &face), c.name + ": CPU face coverage");
    std::vector<uint8_t> png;
    facet::format::encode_png(ref.data(), 320, 240, 3, &png);
    std::ofstream(dir + "/" + c.name + "_cpu.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()),
                                                                           static_cast<std::streamsize>(png.size()));

    const std::string shot = dir + "/" + c.name + "_gpu.png";
    expect(run_viewer(viewer, asset_path, params_file(dir, c.name, good), c, context, shot),
           c.name + ": facet-view --screenshot exits 0");
    std::vector<uint8_t> gpu;
    expect(read_png(shot, 320, 240, &gpu), c.name + ": the screenshot is a 320x240 PNG");
    if (gpu.size() != ref.size()) continue;
    const Agreement a = compare(gpu, ref, face);
    std::printf("%s (yaw %.0f, pitch %.0f): face %u px: PSNR %.2f dB, mean |diff| %.3f; whole image: PSNR %.2f dB, "
                "mean |diff| %.3f\n",
                c.name.c_str(), static_cast<double>(c.yaw_deg), static_cast<double>(c.pitch_deg), a.face_pixels,
                a.face_psnr_db, a.face_mean_abs, a.image_psnr_db, a.image_mean_abs);
    expect(a.face_pixels > 2000, c.name + ": the face covers a real part of the image");
    expect(a.face_psnr_db >= kMinFacePsnrDb, c.name + ": face PSNR >= " + fmt(kMinFacePsnrDb) + " dB");
    expect(a.face_mean_abs <= kMaxFaceMeanAbs, c.name + ": face mean |diff| <= " + fmt(kMaxFaceMeanAbs));
    expect(a.image_psnr_db >= kMinImagePsnrDb, c.name + ": image PSNR >= " + fmt(kMinImagePsnrDb) + " dB");

    // Negative controls: the same threshold must reject a wrong blend and a wrong mesh.
    const std::pair<std::string, const std::vector<float>*> wrong[] = {{"wrong_blend", &wrong_blend},
                                                                       {"wrong_mesh", &wrong_mesh}};
    for (const auto& [what, params] : wrong) {
      const std::string wshot = dir + "/" + c.name + "_" + what + "_gpu.png";
      if (!run_viewer(viewer, asset_path, params_file(dir, c.name + "_" + what, *params), c, context, wshot) ||
          !read_png(wshot, 320, 240, &gpu)) {
        expect(false, c.name + ": " + what + " screenshot");
        continue;
      }
      const Agreement w = compare(gpu, ref, face);
      std::printf("%s with %s: face PSNR %.2f dB, mean |diff| %.3f\n", c.name.c_str(), what.c_str(), w.face_psnr_db,
                  w.face_mean_abs);
      expect(w.face_psnr_db < kMinFacePsnrDb && w.face_mean_abs > kMaxFaceMeanAbs,
             c.name + ": the threshold rejects the " + what + " screenshot");
    }
  }
  if (g_failures) std::fprintf(stderr, "%d check(s) failed\n", g_failures);
  return g_failures ? 1 : 0;
}
