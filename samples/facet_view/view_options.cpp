// Command-line parsing of facet-view (view_options.h).
#include "view_options.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace facet::samples {
namespace {

bool parse_float(const std::string& s, float* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const float v = std::strtof(s.c_str(), &end);
  if (errno != 0 || end == s.c_str() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_uint(const std::string& s, unsigned long lo, unsigned long hi, uint32_t* out) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long v = std::strtoul(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}

bool parse_size(const std::string& s, uint32_t* w, uint32_t* h) {
  const size_t x = s.find_first_of("xX");
  if (x == std::string::npos) return false;
  return parse_uint(s.substr(0, x), 16, 8192, w) && parse_uint(s.substr(x + 1), 16, 8192, h);
}

}  // namespace

const char* view_usage() {
  return "usage: facet-view SUBJECT.glb [--text \"...\"] [--language en|cmn] [--yaw DEG] [--pitch DEG]\n"
         "                  [--roll DEG] [--size WxH] [--lab FILE | --params FILE] [--wireframe] [--layouts]\n"
         "                  [--weights] [--mirror]"
         " [--no-audio] [--screenshot OUT.png [--frames N] [--context auto|glfw|egl]]\n"
         "  Window: drag with the left mouse button to turn the head, type a line on stdin to say it\n"
         "  (\"cmn: ni3 hao3\" for Mandarin), keys M mesh, L 2-D layouts, W weights, R reset pose, Esc quit.\n"
         "  --mirror (or key F): a head turned far to the side the capture views never saw is drawn as the\n"
         "  mirror image of the captured side.\n"
         "  --screenshot: render N frames headless (frame i at time i / frame rate of --text or --lab),\n"
         "  write the last as PNG and exit; under xvfb-run -a (GLFW) or --context egl (EGL surfaceless).\n"
         "  --lab FILE: play a phoneme alignment (.lab or .TextGrid) instead of text (no audio).\n"
         "  --params FILE: fixed frame parameters, K shape coefficients then N texture weights.\n";
}

bool parse_view_options(int argc, char** argv, ViewOptions* out, std::string* problem) {
  ViewOptions o;
  bool frames_given = false;   // --frames counts the frames of --screenshot
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    auto value = [&](std::string* dst) {
      if (i + 1 >= argc) {
        *problem = "option " + a + " needs a value";
        return false;
      }
      *dst = argv[++i];
      return true;
    };
    auto angle = [&](float* dst) {
      if (!value(&v)) return false;
      if (!parse_float(v, dst) || std::fabs(*dst) > 90.0f) {
        *problem = a + " wants degrees within -90..90, got '" + v + "'";
        return false;
      }
      return true;
    };
    if (a == "--screenshot") {
      if (!value(&o.screenshot_path)) return false;
    } else if (a == "--frames") {
      frames_given = true;
      if (!value(&v)) return false;
      if (!parse_uint(v, 1, 100000, &o.frames)) {
        *problem = "--frames wants a count 1..100000, got '" + v + "'";
        return false;
      }
    } else if (a == "--size") {
      if (!value(&v)) return false;
      if (!parse_size(v, &o.width_px, &o.height_px)) {
        *problem = "--size wants WxH with 16..8192 pixels each, got '" + v + "'";
        return false;
      }
    } else if (a == "--yaw") {
      if (!angle(&o.yaw_deg)) return false;
    } else if (a == "--pitch") {
      if (!angle(&o.pitch_deg)) return false;
    } else if (a == "--roll") {
      if (!angle(&o.roll_deg)) return false;
    } else if (a == "--text" || a == "-t") {
      if (!value(&o.text)) return false;
    } else if (a == "--language" || a == "-l") {
      if (!value(&v)) return false;
      if (v == "en" || v == "english") o.language = "en";
      else if (v == "cmn" || v == "zh" || v == "mandarin") o.language = "cmn";
      else {
        *problem = "unknown language '" + v + "' (use en or cmn)";
        return false;
      }
    } else if (a == "--lab") {
      if (!value(&o.lab_path)) return false;
    } else if (a == "--params") {
      if (!value(&o.params_path)) return false;
    } else if (a == "--context") {
      if (!value(&v)) return false;
      if (v == "auto") o.context = ContextKind::kAuto;
      else if (v == "glfw") o.context = ContextKind::kGlfw;
      else if (v == "egl") o.context = ContextKind::kEgl;
      else {
        *problem = "--context wants auto, glfw or egl, got '" + v + "'";
        return false;
      }
    } else if (a == "--mirror") {
      o.mirror = true;
    } else if (a == "--wireframe") {
      o.wireframe = true;
    } else if (a == "--layouts") {
      o.layouts = true;
    } else if (a == "--weights") {
      o.weights = true;
    } else if (a == "--no-audio") {
      o.audio = false;
    } else if (a == "--quiet" || a == "-q") {
      o.quiet = true;
    } else if (a == "-h" || a == "--help") {
      *problem = "help";
      return false;
    } else if (!a.empty() && a[0] == '-') {
      *problem = "unknown option " + a;
      return false;
    } else if (o.asset_path.empty()) {
      o.asset_path = a;
    } else {
      *problem = "unexpected argument '" + a + "'";
      return false;
    }
  }
  if (o.asset_path.empty()) {
    *problem = "no SUBJECT.glb given";
    return false;
  }
  if (frames_given && o.screenshot_path.empty()) {
    *problem = "--frames counts the frames of --screenshot: use it with --screenshot";
    return false;
  }
  if (!o.screenshot_path.empty()) {
    const std::string& p = o.screenshot_path;
    const std::string ext = p.size() >= 4 ? p.substr(p.size() - 4) : "";
    if (ext != ".png" && ext != ".PNG") {
      *problem = "--screenshot writes PNG images: give a name ending in .png, got '" + p + "'";
      return false;
    }
  }
  if (o.context == ContextKind::kEgl && o.screenshot_path.empty()) {
    *problem = "--context egl has no window: use it with --screenshot";
    return false;
  }
  if (!o.text.empty() + !o.lab_path.empty() + !o.params_path.empty() > 1) {
    *problem = "--text, --lab and --params each set the frame parameters: give one";
    return false;
  }
  *out = std::move(o);
  return true;
}

}  // namespace facet::samples
