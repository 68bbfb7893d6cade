// facet-synth-bench: how long the synthetic subject takes to render one image, stage by stage.
//
//   facet-synth-bench [--repeats N] [--width W --height H]
//
// Builds the default subject (seed 1) once, then renders a speaking frame (open jaw, teeth shown)
// N times per camera (frontal, half-profile, 60 degree novel view) and prints the median and the
// minimum per image of: deform + normals, the renderer (vertex shading, rasterization, resolve),
// and encoding the image as JPEG (the corpus default). The minimum is the figure that the shared
// machine's noise disturbs least; the ratio of the renderer to the whole is printed next to it.
// It also prints the number of images `facet-corpus synth --sentences 40` renders and the CPU time
// that implies, which is what the under-a-minute goal of the demo corpus depends on.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "head_model.h"
#include "rasterizer.h"
#include "scene.h"
#include "skin_texture.h"

namespace synth = facet::exporter::synth;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct Series {
  std::vector<double> v;
  double median() const {
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    return s.empty() ? 0 : s[s.size() / 2];
  }
  double min() const { return v.empty() ? 0 : *std::min_element(v.begin(), v.end()); }
};

}  // namespace

int main(int argc, char** argv) {
  int repeats = 25, width = 640, height = 480;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    // A whole number in [lo, hi] (digits only): "1x" or a size the machine cannot hold is refused.
    auto value = [&](int* out, int lo, int hi) {
      const char* v = i + 1 < argc ? argv[++i] : "";
      char* end = nullptr;
      const long n = std::strtol(v, &end, 10);
      if (!*v || *end != '\0' || n < lo || n > hi) {
        std::fprintf(stderr, "facet-synth-bench: %s needs a whole number from %d to %d, got '%s'\n", a.c_str(), lo, hi, v);
        std::exit(2);
      }
      *out = static_cast<int>(n);
    };
    if (a == "--repeats") value(&repeats, 1, 100000);
    else if (a == "--width") value(&width, 64, 4096);
    else if (a == "--height") value(&height, 64, 4096);
    else {
      std::fprintf(stderr, "usage: facet-synth-bench [--repeats N] [--width W --height H]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  const auto t_model = Clock::now();
  const synth::HeadModel model(1);
  synth::Texture atlas = synth::make_head_atlas(model, 1, 1);
  atlas.build_mips();
  std::printf("subject: %zu vertices, %zu closed + %zu open triangles, atlas %dx%d (built in %.0f ms, 1 thread)\n",
              model.rest_positions().size(), model.closed_triangles().size() / 3, model.open_triangles().size() / 3,
              atlas.width, atlas.height, ms_since(t_model));

  facet::exporter::Articulation speaking;
  speaking.jaw_open = 0.7f;
  speaking.teeth_show = 0.5f;
  speaking.tongue_height = 0.3f;
  synth::HeadPose pose;
  pose.yaw = 0.03;
  pose.pitch = -0.02;
  std::vector<synth::Vec3> rest, world, normals;
  std::vector<uint8_t> bgr(static_cast<size_t>(width) * height * 3), jpeg;
  const std::vector<int> jpeg_params = {cv::IMWRITE_JPEG_QUALITY, 95};
  synth::ViewRenderer renderer(model, atlas);

  std::printf("%-22s %14s %14s %14s %14s %9s\n", "camera (ms per image)", "deform median", "render median",
              "render min", "encode median", "render %");
  double total_min = 0;
  const double yaws[3] = {0.0, 45.0, 60.0};
  const char* names[3] = {"view 1 (frontal)", "view 2 (45 deg)", "novel 60 deg"};
  for (int c = 0; c < 3; ++c) {
    const synth::PinholeCamera cam = synth::orbit_camera(yaws[c], width, height);
    const std::vector<uint8_t> backdrop = synth::make_backdrop(width, height, c == 1 ? 1 : 0, 1);
    Series deform, render, encode;
    for (int r = 0; r < repeats + 2; ++r) {
      auto t = Clock::now();
      model.deform(speaking, &rest);
      const synth::Mat3 R = pose.rotation();
      world.resize(rest.size());
      for (size_t i = 0; i < rest.size(); ++i) world[i] = R * rest[i] + pose.translation;
      synth::vertex_normals(world, model, &normals);
      const double d = ms_since(t);
      t = Clock::now();
      renderer.render(world, normals, cam, backdrop, &bgr);
      const double rd = ms_since(t);
      t = Clock::now();
      const cv::Mat img(height, width, CV_8UC3, bgr.data());
      cv::imencode(".jpg", img, jpeg, jpeg_params);
      const double e = ms_since(t);
      if (r < 2) continue;   // warm-up
      deform.v.push_back(d);
      render.v.push_back(rd);
      encode.v.push_back(e);
    }
    const double whole = deform.median() + render.median() + encode.median();
    std::printf("%-22s %14.2f %14.2f %14.2f %14.2f %8.0f%%\n", names[c], deform.median(), render.median(), render.min(),
                encode.median(), 100.0 * render.median() / whole);
    total_min += deform.min() + render.min() + encode.min();
  }
  // The demo corpus: 3144 frames per view (40 sentences) + 9 novel sequences of ~80 frames.
  constexpr double kDemoImages = 2 * 3144 + 9 * 80;
  const double per_image = total_min / 3;
  std::printf("per image (min of each stage, mean of the cameras): %.2f ms; the 40-sentence demo corpus renders "
              "about %.0f images: %.1f s of CPU, %.1f s on 2 cores\n",
              per_image, kDemoImages, per_image * kDemoImages / 1000, per_image * kDemoImages / 2000);
  return 0;
}
