// facet-view's command line: the asset, the window or the headless screenshot, the pose, what to
// say, which overlays to show.
//
//   facet::samples::ViewOptions opt;
//   std::string problem;
//   if (!facet::samples::parse_view_options(argc, argv, &opt, &problem)) { ... }
#pragma once

#include <cstdint>
#include <string>

namespace facet::samples {

// How the GL context is made. kAuto: a GLFW window when a display is reachable, otherwise (only
// with --screenshot) an EGL surfaceless context.
enum class ContextKind : uint8_t { kInvalid = 0, kAuto = 1, kGlfw = 2, kEgl = 3 };

struct ViewOptions {
  std::string asset_path;           // SUBJECT.glb
  std::string screenshot_path;      // non-empty: render headless, write this PNG, exit
  uint32_t frames = 1;              // --frames N: frames rendered before the screenshot
  uint32_t width_px = 0;            // output size; 0 = the frontal capture camera's size
  uint32_t height_px = 0;
  float yaw_deg = 0.0f;             // head pose, degrees (mouse drag changes yaw and pitch)
  float pitch_deg = 0.0f;
  float roll_deg = 0.0f;
  std::string text;                 // said at start; frame i of the screenshot is at i / rate
  std::string language = "en";      // "en" or "cmn"
  std::string lab_path;             // or a phoneme alignment (.lab / .TextGrid) to play, no audio
  std::string params_path;          // fixed parameters: K shape then N texture values (text)
  ContextKind context = ContextKind::kAuto;
  bool wireframe = false;           // overlays, toggled by keys M, L, W in the window
  bool layouts = false;
  bool weights = false;
  bool audio = true;                // play the speech with aplay / ffplay when one exists
  bool mirror = false;              // --mirror: far side as the captured side's mirror image (key F)
  bool quiet = false;
};

// Parses argv. On failure returns false with the reason in *problem ("help" for -h). No I/O.
bool parse_view_options(int argc, char** argv, ViewOptions* out, std::string* problem);

const char* view_usage();

}  // namespace facet::samples
