// facet/exporter/synth.h — the synthetic talking subject: writes a complete Facet corpus
// (docs/corpus-format.md) of a procedural head speaking real sentences, with full ground truth.
//
// It is the input of the demo, the fixture of the end-to-end tests and the yardstick of quality: a
// 3-D head with real depth (nose, cheeks, chin, ears), lips, teeth, tongue and a dark mouth cavity,
// textured skin, its own coarticulated articulation model driven by espeak-ng phoneme timings,
// rendered by a software rasterizer (z-buffer, perspective-correct texturing, 2x2 supersampling)
// from two calibrated cameras (view 0 frontal, view 1 at 45 degrees yaw), with small residual head
// motion and noisy iBUG-68 landmarks that are real points of the rendered geometry.
//
//   facet::exporter::SynthOptions options;
//   options.out_dir = "corpus";
//   options.sentences = 40;
//   facet::exporter::SynthReport report;
//   facet::format::Error err = facet::exporter::synthesize_corpus(options, &report);
//
// Deterministic: the same options and kSynthVersion give the same bytes, whatever the thread count.
// Thread safety: synthesize_corpus may run concurrently for different out_dir values.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "facet/format/error.h"

namespace facet::exporter {

// Bumped whenever the output for given options changes.
constexpr const char* kSynthVersion = "1";

struct SynthOptions {
  std::string out_dir;                  // created if missing; its corpus folders are emptied first
  uint64_t seed = 1;                    // subject proportions, skin, head motion, noise, sentence order
  uint32_t sentences = 40;              // utterances (built-in sentences, repeated if more are asked)
  std::string language = "en";          // "en" (voice en) or "cmn" (voice cmn-latn-pinyin)
  uint32_t width_px = 640, height_px = 480;
  // Frame files: "jpg" (quality 95, the default: about 13 times faster to write than PNG and 5
  // times smaller) or "png" (lossless). Novel-view renders and chessboards use the same format.
  std::string image_format = "jpg";
  double frame_rate_hz = 25.0;
  double landmark_noise_px = 0.7;       // sigma of the Gaussian pixel noise added to the .pts files
  uint32_t threads = 2;
  uint32_t novel_view_utterances = 3;   // the last N utterances get held-out novel-view renders
  std::vector<double> novel_yaws_deg = {15.0, 30.0, 60.0};
  uint32_t chessboard_poses = 10;
  bool progress = false;                // print progress on stderr
  // Sentences to speak instead of the built-in ones (empty: built-in).
  std::vector<std::string> texts;
};

struct SynthReport {
  uint32_t frames = 0;                  // per view
  uint32_t utterances = 0;
  double speech_s = 0;
  double elapsed_s = 0;
};

// Writes the corpus. Errors: kInvalidArgument (options), kIoError (cannot write), kInternal
// (espeak-ng failed).
format::Error synthesize_corpus(const SynthOptions& options, SynthReport* report = nullptr);

}  // namespace facet::exporter
