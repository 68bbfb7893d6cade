// facet-view: plays a Facet avatar in real time on the GPU (OpenGL 3.3 core), the way an engine
// would: the SDK plans speech and evaluates each frame's morph weights, texture weights and view
// blend; the GPU morphs the mesh, blends the prototype texture arrays and composites the rigid
// part over the background (avatar_renderer.h, shaders.h).
//
//   facet-view subject.glb                       # window; type a sentence + Enter to hear it
//   facet-view subject.glb --text "Hello." --screenshot hello.png --frames 20 --yaw 20
//   xvfb-run -a facet-view subject.glb --screenshot out.png      # headless (or --context egl)
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "avatar_renderer.h"
#include "facet/facet.hpp"
#include "facet/format/gltf_io.h"
#include "facet/format/image_codec.h"
#include "gl_context.h"
#include "output_camera.h"
#include "speech_channel.h"
#include "view_options.h"

extern char** environ;

namespace {

using facet::samples::ViewOptions;
constexpr float kDegToRad = 3.14159265358979323846f / 180.0f;

int fail(const std::string& message) {
  std::fprintf(stderr, "facet-view: %s\n", message.c_str());
  return 1;
}

std::string load_problem(const std::string& path, const facet::format::Error& err) {
  using facet::format::ErrorCode;
  switch (err.code) {
    case ErrorCode::kIoError:
      return "cannot read " + path + ": " + err.message;
    case ErrorCode::kNotGlb:
    case ErrorCode::kTruncated:
    case ErrorCode::kJsonParse:
    case ErrorCode::kNotGltf:
    case ErrorCode::kNotFacetAsset:
      return path + " is not a Facet asset (a .glb with the FACET_talking_head extension): " + err.to_string();
    default:
      return "cannot load " + path + ": " + err.to_string();
  }
}

// K shape coefficients then N texture weights, whitespace-separated, '#' starts a comment.
bool read_params(const std::string& path, size_t count, std::vector<float>* out, std::string* problem) {
  std::ifstream in(path);
  if (!in) {
    *problem = "cannot read the parameter file " + path;
    return false;
  }
  std::vector<float> v;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    line = line.substr(0, line.find('#'));
    std::istringstream ss(line);
    std::string tok;
    while (ss >> tok) {
      char* end = nullptr;
      const float x = std::strtof(tok.c_str(), &end);
      if (*end != '\0' || !std::isfinite(x)) {
        *problem = path + ":" + std::to_string(line_no) + ": '" + tok + "' is not a finite number";
        return false;
      }
      v.push_back(x);
    }
  }
  if (v.size() != count) {
    *problem = path + " has " + std::to_string(v.size()) + " values; this avatar needs " + std::to_string(count) +
               " (shape coefficients, then texture weights)";
    return false;
  }
  *out = std::move(v);
  return true;
}

// The resting face: the silence class's mean parameters.
std::vector<float> resting_params(const facet::Avatar& a) {
  const facet::Span<const float> m = a.class_mean(a.silence_class());
  return std::vector<float>(m.data, m.data + m.size);
}

// Plays a WAVE image with the first player found (aplay, ffplay, paplay); returns the child pid.
pid_t play_audio(const std::vector<uint8_t>& wav, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return -1;
  const bool ok = std::fwrite(wav.data(), 1, wav.size(), f) == wav.size();
  std::fclose(f);
  if (!ok) return -1;
  const std::vector<std::vector<std::string>> players = {
      {"aplay", "-q", path}, {"ffplay", "-nodisp", "-autoexit", "-loglevel", "quiet", path}, {"paplay", path}};
  for (const auto& cmd : players) {
    std::vector<char*> argv;
    for (const std::string& s : cmd) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    pid_t pid = -1;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", 1, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", 1, 0);
    const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc == 0) return pid;
  }
  return -1;
}

struct Viewer {
  const facet::Avatar* avatar = nullptr;
  facet::samples::AvatarRenderer* gpu = nullptr;
  facet::samples::Overlays overlays;
  float yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  bool mirror = false;   // key F
  bool dragging = false;
  double last_x = 0, last_y = 0;
};

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
  switch (key) {
    case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(w, GLFW_TRUE); break;
    case GLFW_KEY_M: v->overlays.wireframe = !v->overlays.wireframe; break;
    case GLFW_KEY_L: v->overlays.layouts = !v->overlays.layouts; break;
    case GLFW_KEY_W: v->overlays.weights = !v->overlays.weights; break;
    case GLFW_KEY_R: v->yaw_deg = v->pitch_deg = v->roll_deg = 0; break;
    case GLFW_KEY_F: v->mirror = !v->mirror; break;
    default: break;
  }
}

void on_button(GLFWwindow* w, int button, int action, int) {
  auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
  if (button != GLFW_MOUSE_BUTTON_LEFT) return;
  v->dragging = action == GLFW_PRESS;
  glfwGetCursorPos(w, &v->last_x, &v->last_y);
}

void on_cursor(GLFWwindow* w, double x, double y) {
  auto* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
  if (!v->dragging) return;
  // Orbit: dragging right turns the face to the viewer's right (+yaw), down tilts it down.
  v->yaw_deg = std::clamp(v->yaw_deg + 0.3f * static_cast<float>(x - v->last_x), -70.0f, 70.0f);
  v->pitch_deg = std::clamp(v->pitch_deg + 0.3f * static_cast<float>(y - v->last_y), -40.0f, 40.0f);
  v->last_x = x, v->last_y = y;
}

}  // namespace

int main(int argc, char** argv) {
  ViewOptions opt;
  std::string problem;
  if (!facet::samples::parse_view_options(argc, argv, &opt, &problem)) {
    if (problem == "help") {
      std::fputs(facet::samples::view_usage(), stdout);
      return 0;
    }
    std::fprintf(stderr, "facet-view: %s\n%s", problem.c_str(), facet::samples::view_usage());
    return 64;
  }

  // The asset once: the SDK's Avatar from it, and the rigid part's UVs for the GPU mesh.
  facet::format::Asset asset;
  const facet::format::Error ferr = facet::format::read_glb_file(opt.asset_path, &asset);
  if (!ferr.ok()) return fail(load_problem(opt.asset_path, ferr));
  facet::Avatar avatar;
  const facet::Error aerr = facet::Avatar::create(asset, &avatar);
  if (!aerr.ok()) return fail(opt.asset_path + " is a Facet asset that does not load:\n" + aerr.message);
  const std::vector<float> rigid_uv0 = std::move(asset.rigid.uv0), rigid_uv1 = std::move(asset.rigid.uv1);
  asset = facet::format::Asset();  // the encoded images are no longer needed

  const uint32_t K = avatar.shape_mode_count(), N = avatar.prototype_count();
  std::vector<float> fixed = resting_params(avatar);
  if (!opt.params_path.empty() && !read_params(opt.params_path, size_t{K} + N, &fixed, &problem)) return fail(problem);
  std::optional<facet::samples::Utterance> utterance;
  if (!opt.text.empty()) {
    facet::samples::Utterance u;
    if (!make_utterance(avatar, opt.text, opt.language, &u, &problem)) return fail(problem);
    utterance = std::move(u);
  }
  if (!opt.lab_path.empty()) {
    facet::samples::Utterance u;
    const facet::Error perr = facet::plan_trajectory_from_file(avatar, opt.lab_path, {}, &u.trajectory);
    if (!perr.ok()) return fail("cannot play " + opt.lab_path + ": " + perr.message);
    // Phonemes outside the avatar's inventory play as silence; say so, as facet-talk does.
    for (const std::string& w : u.trajectory.warnings()) std::fprintf(stderr, "facet-view: %s\n", w.c_str());
    u.text = opt.lab_path;
    u.duration_s = u.trajectory.duration_s();
    utterance = std::move(u);
  }

  const facet::Camera capture = avatar.capture_camera(0);
  const uint32_t W = opt.width_px ? opt.width_px : capture.width_px;
  const uint32_t H = opt.height_px ? opt.height_px : capture.height_px;
  const facet::Camera camera = facet::samples::resized_camera(capture, W, H);
  const bool headless = !opt.screenshot_path.empty();
  // A small capture size gets a bigger window; the image itself stays W x H.
  const uint32_t zoom = headless ? 1 : std::max(1u, 720u / std::max(W, 1u));
  auto ctx = facet::samples::GlContext::create(opt.context, !headless, W * zoom, H * zoom, "facet-view", &problem);
  if (!ctx) return fail(problem);
  const std::string renderer_name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const std::string gl_version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  if (!opt.quiet)
    std::printf("facet-view: %s, %s, OpenGL %s; avatar %u modes, %u prototypes, %u + %u vertices\n", ctx->kind_name(),
                renderer_name.c_str(), gl_version.c_str(), K, N, avatar.vertex_count(), avatar.rigid_vertex_count());

  int rc = 0;
  {
    facet::samples::AvatarRenderer gpu;
    if (!gpu.init(avatar, rigid_uv0, rigid_uv1, &problem)) return fail(problem);
    std::vector<float> params(size_t{K} + N);
    const double rate = avatar.frame_rate_hz();
    auto frame_params = [&](double t) {
      if (utterance && t <= utterance->trajectory.duration_s()) {
        utterance->trajectory.sample(t, params);
      } else {
        params = fixed;
      }
    };
    auto frame_input = [&](float yaw, float pitch, float roll, bool mirror) {
      facet::samples::FrameInput in;
      in.shape = facet::Span<const float>(params.data(), K);
      in.texture = facet::Span<const float>(params.data() + K, N);
      in.pose = {yaw * kDegToRad, pitch * kDegToRad, roll * kDegToRad};
      in.camera = camera;
      in.mirror_far_side = mirror;
      return in;
    };

    if (headless) {
      // Frame i stands for time i / rate of the utterance; each frame is finished before the next
      // (as a swap would), so the rate printed is frames really rendered.
      facet::samples::Overlays ov{opt.wireframe, opt.layouts, opt.weights};
      // The first frame also compiles the shaders' code paths in the driver: timed apart.
      using Clock = std::chrono::steady_clock;
      const auto t0 = Clock::now();
      auto t1 = t0;
      for (uint32_t i = 0; i < opt.frames; ++i) {
        frame_params(static_cast<double>(i) / rate);
        if (!gpu.render(frame_input(opt.yaw_deg, opt.pitch_deg, opt.roll_deg, opt.mirror), ov, &problem))
          return fail(problem);
        gpu.finish();
        if (i == 0) t1 = Clock::now();
      }
      const double first_s = std::chrono::duration<double>(t1 - t0).count();
      const double rest_s = std::chrono::duration<double>(Clock::now() - t1).count();
      std::vector<uint8_t> rgb, png;
      gpu.read_rgb(&rgb);
      const facet::format::Error perr = facet::format::encode_png(rgb.data(), W, H, 3, &png);
      if (!perr.ok()) return fail("cannot encode the screenshot: " + perr.to_string());
      FILE* f = std::fopen(opt.screenshot_path.c_str(), "wb");
      if (!f || std::fwrite(png.data(), 1, png.size(), f) != png.size()) {
        if (f) std::fclose(f);
        return fail("cannot write " + opt.screenshot_path);
      }
      std::fclose(f);
      if (!opt.quiet) {
        const facet::samples::FrameWeights& w = gpu.weights();
        std::printf("facet-view: rendered %u frame(s) %ux%u: first %.1f ms", opt.frames, W, H, first_s * 1e3);
        if (opt.frames > 1)
          std::printf(", then %.2f ms per frame = %.1f frames/s", rest_s * 1e3 / (opt.frames - 1),
                      (opt.frames - 1) / std::max(rest_s, 1e-9));
        std::printf(" (%s)\n", renderer_name.c_str());
        std::printf("facet-view: last frame t=%.3f s, yaw %.1f deg, rho = (%.3f, %.3f)\n",
                    static_cast<double>(opt.frames - 1) / rate, static_cast<double>(opt.yaw_deg),
                    static_cast<double>(w.blend.rho[0]), static_cast<double>(w.blend.rho[1]));
        std::printf("facet-view: wrote %s\n", opt.screenshot_path.c_str());
      }
    } else {
      Viewer viewer;
      viewer.avatar = &avatar;
      viewer.gpu = &gpu;
      viewer.overlays = {opt.wireframe, opt.layouts, opt.weights};
      viewer.yaw_deg = opt.yaw_deg, viewer.pitch_deg = opt.pitch_deg, viewer.roll_deg = opt.roll_deg;
      viewer.mirror = opt.mirror;
      GLFWwindow* win = ctx->window();
      glfwSetWindowUserPointer(win, &viewer);
      glfwSetKeyCallback(win, on_key);
      glfwSetMouseButtonCallback(win, on_button);
      glfwSetCursorPosCallback(win, on_cursor);
      facet::samples::SpeechChannel channel(avatar, opt.language);
      channel.listen_to_stdin();
      std::printf("facet-view: type a sentence and Enter to say it (\"cmn: ni3 hao3\" for Mandarin, /quit to "
                  "end); drag to turn the head; M mesh, L layouts, W weights, R reset, Esc quit\n");
      std::fflush(stdout);
      std::error_code tmp_err;
      const std::string wav_path =
          (std::filesystem::temp_directory_path(tmp_err) / ("facet-view-" + std::to_string(getpid()) + ".wav")).string();
      pid_t player = -1;
      auto start_speaking = [&](facet::samples::Utterance&& u) {
        if (player > 0) kill(player, SIGTERM), waitpid(player, nullptr, 0), player = -1;
        if (opt.audio && !u.wav.empty()) player = play_audio(u.wav, wav_path);
        utterance = std::move(u);
        std::printf("facet-view: saying \"%s\" (%.2f s)\n", utterance->text.c_str(), utterance->duration_s);
        std::fflush(stdout);
      };
      using Clock = std::chrono::steady_clock;
      auto speech_start = Clock::now();
      if (utterance) start_speaking(std::move(*utterance)), speech_start = Clock::now();
      const auto run_t0 = Clock::now();
      auto fps_t0 = run_t0;
      int fps_frames = 0;
      uint64_t total_frames = 0;
      while (!glfwWindowShouldClose(win)) {
        glfwPollEvents();
        double t = std::chrono::duration<double>(Clock::now() - speech_start).count();
        // Sentences queue up: the next one starts when the current one has been said (its audio
        // and its trajectory both over).
        auto said = [&]() {
          return !utterance || t > std::max(utterance->duration_s, utterance->trajectory.duration_s());
        };
        if (said())
          if (auto u = channel.take()) start_speaking(std::move(*u)), speech_start = Clock::now(), t = 0;
        if (player > 0 && waitpid(player, nullptr, WNOHANG) == player) player = -1;
        // "/quit" on stdin: close once the current sentence has been said.
        if (channel.quit_requested() && said()) break;
        frame_params(t);
        if (!gpu.render(frame_input(viewer.yaw_deg, viewer.pitch_deg, viewer.roll_deg, viewer.mirror), viewer.overlays,
                        &problem)) {
          rc = fail(problem);
          break;
        }
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(win, &fw, &fh);
        gpu.present(fw, fh);
        ctx->swap_buffers();
        ++fps_frames;
        ++total_frames;
        const double el = std::chrono::duration<double>(Clock::now() - fps_t0).count();
        if (el >= 1.0) {
          char title[128];
          std::snprintf(title, sizeof title, "facet-view  %.0f fps  yaw %.0f  pitch %.0f", fps_frames / el,
                        static_cast<double>(viewer.yaw_deg), static_cast<double>(viewer.pitch_deg));
          glfwSetWindowTitle(win, title);
          fps_t0 = Clock::now();
          fps_frames = 0;
        }
      }
      if (player > 0) kill(player, SIGTERM), waitpid(player, nullptr, 0);
      std::remove(wav_path.c_str());
      const double run_s = std::chrono::duration<double>(Clock::now() - run_t0).count();
      std::printf("facet-view: %llu frames in %.2f s (%.1f frames/s)\n", static_cast<unsigned long long>(total_frames),
                  run_s, static_cast<double>(total_frames) / std::max(run_s, 1e-9));
    }
  }
  return rc;
}
