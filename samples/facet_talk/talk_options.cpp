// Command-line parsing of facet-talk (talk_options.h).
#include "talk_options.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "facet/format/number_text.h"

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

bool parse_count(const std::string& s, uint32_t lo, uint32_t hi, uint32_t* out) {
  uint64_t v = 0;
  if (!facet::format::parse_whole_number(s, lo, hi, &v)) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}

bool parse_size(const std::string& s, uint32_t* w, uint32_t* h) {
  const size_t x = s.find_first_of("xX");
  if (x == std::string::npos) return false;
  return parse_count(s.substr(0, x), 16, 8192, w) && parse_count(s.substr(x + 1), 16, 8192, h);
}

bool all_space(const std::string& s) {
  for (unsigned char c : s)
    if (!std::isspace(c)) return false;
  return true;
}

}  // namespace

bool wants_mp4(const std::string& output) {
  if (output.size() < 4) return false;
  std::string ext = output.substr(output.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".mp4";
}

std::string contact_sheet_path(const std::string& output) {
  std::string base = output;
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  if (wants_mp4(base)) base.resize(base.size() - 4);
  return base + "_contact.png";
}

const char* talk_usage() {
  return "usage: facet-talk SUBJECT.glb --text \"...\" [--language en|cmn] [--pose \"yaw0:yaw1\"]\n"
         "                  [--size WxH] [--threads N] [--gltf ANIMATION.glb] [--mirror] [--quiet] -o OUT\n"
         "  OUT ending in .mp4: H.264 video with the speech audio (AAC), made by the ffmpeg program;\n"
         "  any other OUT: a folder of PNG frames plus speech.wav. Both also write OUT_contact.png.\n"
         "  --pose: head yaw in degrees at the start and the end of the sentence (e.g. \"0:35\").\n"
         "  --mirror: a head turned more than 37 degrees to the side the capture views never saw (positive\n"
         "  yaw) is drawn as the mirror image of the captured side.\n"
         "  --language cmn: Mandarin, as Han characters or tone-numbered pinyin (\"ni3 hao3\").\n";
}

bool parse_talk_options(int argc, char** argv, TalkOptions* out, std::string* problem) {
  TalkOptions o;
  bool have_text = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* v) {
      if (i + 1 >= argc) {
        *problem = "option " + a + " needs a value";
        return false;
      }
      *v = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--text" || a == "-t") {
      if (!value(&o.text)) return false;
      have_text = true;
    } else if (a == "--language" || a == "-l") {
      if (!value(&v)) return false;
      if (v == "en" || v == "english") o.language = "en";
      else if (v == "cmn" || v == "zh" || v == "mandarin") o.language = "cmn";
      else {
        *problem = "unknown language '" + v + "' (use en or cmn)";
        return false;
      }
    } else if (a == "--pose") {
      if (!value(&v)) return false;
      const size_t c = v.find(':');
      if (c == std::string::npos) {
        if (!parse_float(v, &o.yaw0_deg)) {
          *problem = "--pose wants \"yaw0:yaw1\" in degrees, got '" + v + "'";
          return false;
        }
        o.yaw1_deg = o.yaw0_deg;
      } else if (!parse_float(v.substr(0, c), &o.yaw0_deg) || !parse_float(v.substr(c + 1), &o.yaw1_deg)) {
        *problem = "--pose wants \"yaw0:yaw1\" in degrees, got '" + v + "'";
        return false;
      }
      if (std::fabs(o.yaw0_deg) > 90.0f || std::fabs(o.yaw1_deg) > 90.0f) {
        *problem = "--pose yaw must lie within -90..90 degrees";
        return false;
      }
    } else if (a == "--size") {
      if (!value(&v)) return false;
      if (!parse_size(v, &o.width_px, &o.height_px)) {
        *problem = "--size wants WxH with 16..8192 pixels each, got '" + v + "'";
        return false;
      }
    } else if (a == "--threads") {
      if (!value(&v)) return false;
      if (!parse_count(v, 1, kMaxThreads, &o.threads)) {
        *problem = "--threads needs a whole number from 1 to " + std::to_string(kMaxThreads) + ", got '" + v + "'";
        return false;
      }
    } else if (a == "--gltf") {
      if (!value(&o.gltf_output)) return false;
    } else if (a == "-o" || a == "--out") {
      if (!value(&o.output)) return false;
    } else if (a == "--quiet" || a == "-q") {
      o.quiet = true;
    } else if (a == "--mirror") {
      o.mirror_far_side = true;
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
  if (!have_text || all_space(o.text)) {
    *problem = "the text is empty: give the sentence to speak with --text \"...\"";
    return false;
  }
  if (o.output.empty()) {
    *problem = "no output given (-o OUT.mp4 or -o FOLDER)";
    return false;
  }
  *out = std::move(o);
  return true;
}

}  // namespace facet::samples
