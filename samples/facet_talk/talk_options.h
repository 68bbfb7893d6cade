// facet-talk's command line: what to say, in which language, how the head turns, where to write.
//
//   facet::samples::TalkOptions opt;
//   std::string problem;
//   if (!facet::samples::parse_talk_options(argc, argv, &opt, &problem)) {
//     std::fprintf(stderr, "facet-talk: %s\n%s", problem.c_str(), facet::samples::talk_usage());
//   }
#pragma once

#include <cstdint>
#include <string>

namespace facet::samples {

// The most render threads --threads accepts (each holds a workspace of its own).
constexpr uint32_t kMaxThreads = 256;

struct TalkOptions {
  std::string asset_path;        // SUBJECT.glb
  std::string text;              // UTF-8; Mandarin as Han characters or tone-numbered pinyin
  std::string language = "en";   // "en" or "cmn"
  float yaw0_deg = 0.0f;         // head yaw at the start of the sentence, degrees
  float yaw1_deg = 0.0f;         // ... and at its end (eased in and out between them)
  uint32_t width_px = 0;         // output size; 0 = the capture camera's size (made even)
  uint32_t height_px = 0;
  std::string output;            // OUT.mp4 (video + audio) or OUT (a folder of PNG frames)
  std::string gltf_output;       // optional: avatar + utterance as a glTF animation
  uint32_t threads = 0;          // render threads, 1..kMaxThreads; 0 = one per hardware thread
  bool quiet = false;            // no progress line
  // --mirror: a head turned far to the side the capture views never saw is drawn as the mirror
  // image of the captured side (SynthesizeJob::mirror_far_side); default: the head as captured.
  bool mirror_far_side = false;
};

// True when OUT names an mp4 file (extension .mp4, any case); else OUT is a PNG folder.
bool wants_mp4(const std::string& output);

// Path of the contact sheet for OUT: "clip.mp4" -> "clip_contact.png", "frames" ->
// "frames_contact.png" (next to the folder, not inside it).
std::string contact_sheet_path(const std::string& output);

// Parses argv. On failure returns false and says why in *problem. Pure (no I/O).
bool parse_talk_options(int argc, char** argv, TalkOptions* out, std::string* problem);

// The usage text (static string).
const char* talk_usage();

}  // namespace facet::samples
