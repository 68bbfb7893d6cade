// facet/exporter/corpus.h — the Facet corpus on disk (docs/corpus-format.md) and its lazy reader.
//
// A corpus is what the exporter learns a person from (paper section 1): two synchronized,
// calibrated views of a speaking subject, iBUG-68 landmarks, phoneme alignments, the utterance
// list, the calibration, and — for the synthetic subject — a truth/ folder. Corpus::open reads only
// the manifest and the utterance list; frames, landmarks, alignments, calibration and truth are
// read on request, so a corpus of any length is streamed, never held in memory.
//
//   facet::exporter::Corpus corpus;
//   facet::format::Error err = facet::exporter::Corpus::open("c", &corpus);
//   if (!err.ok()) { std::fprintf(stderr, "%s\n", err.to_string().c_str()); return 2; }
//   for (const facet::exporter::Utterance& u : corpus.utterances()) {
//     std::vector<facet::TimedPhoneme> phones;
//     err = corpus.load_alignment(u, &phones);
//     for (uint32_t f = u.first_frame; f <= u.last_frame; ++f) {
//       cv::Mat frontal;                              // 8-bit BGR, manifest size
//       err = corpus.load_image(f, 0, &frontal);
//       facet::exporter::FrameLandmarks lm;
//       if (corpus.has_landmarks(f, 0)) err = corpus.load_landmarks(f, 0, &lm);
//     }
//   }
//
// Conventions (as facet/format/asset.h): model space in glTF axes, metres, +Y up, +Z out of the
// face, origin at the head's rotation centre; cameras in OpenCV convention Xc = R * X + t; view 0
// frontal, view 1 the half-profile (~45 deg yaw); pixel origin at the top-left corner of the
// top-left pixel (pixel centres at i + 0.5). Frames are numbered 0..frame_count-1 over the whole
// corpus; utterance u covers frames [first_frame, last_frame] and its alignment times are seconds
// from u's first frame, i.e. frame f shows time (f - first_frame) / frame_rate_hz.
//
// Phoneme symbols: alignments written by Facet (the synthetic subject) use espeak-ng 1.51's phoneme
// mnemonics exactly as its phoneme events name them (English "aI", "tS", "@", "3:", Mandarin
// "tS;", "s.", "iE" ...), with every pause ("_", "_:", "_|") and the gaps written as "sil". Real
// recordings aligned by the Montreal Forced Aligner with ARPAbet ("AA1", "HH", "sil"/"sp"/"spn") are
// accepted too (manifest "phoneme_set": "arpabet"); the exporter's phoneme inventory maps them.
//
// Thread safety: a Corpus is immutable after open(); all const methods may be called from several
// threads at once (each call opens its own files).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "facet/alignment.h"
#include "facet/format/asset.h"
#include "facet/format/error.h"

namespace facet::exporter {

// Version of the corpus layout that this reader reads (manifest "format_version").
constexpr uint32_t kCorpusFormatVersion = 1;
constexpr uint32_t kIbugLandmarkCount = 68;

// One capture view as the manifest declares it.
struct CorpusView {
  std::string name;             // "frontal", "half_profile"
  std::string frames_dir;       // relative to the corpus root, e.g. "frames/view0"
  std::string landmarks_dir;    // relative, e.g. "landmarks/view0"
  uint32_t width_px = 0;        // every frame of the view has this size
  uint32_t height_px = 0;
  double yaw_deg = 0;           // nominal yaw of the view (informative; the calibration is exact)
};

// Which phoneme symbols the alignments use.
enum class PhonemeSet {
  kInvalid = 0,
  kEspeakNg,   // espeak-ng phoneme mnemonics of the manifest's language, silence "sil"
  kArpabet,    // CMU ARPAbet with optional stress digits (Montreal Forced Aligner english models)
};

// The chessboard used for the calibration pairs.
struct ChessboardSpec {
  std::string dir;              // relative, holds view0/NN.png and view1/NN.png; empty: none
  uint32_t inner_cols = 0;      // inner corners per row
  uint32_t inner_rows = 0;
  double square_m = 0;          // side of one square in metres
};

// manifest.json (docs/corpus-format.md).
struct CorpusManifest {
  uint32_t format_version = 0;
  std::string subject;
  std::string generator;        // program and version that wrote the corpus
  double frame_rate_hz = 0;     // frames per second of both views (synchronized)
  uint32_t frame_count = 0;     // frames per view
  std::string image_format;     // file extension of frames: "png" or "jpg"
  std::string language;         // "en", "cmn"
  std::string landmark_markup;  // "ibug68"
  PhonemeSet phoneme_set = PhonemeSet::kInvalid;
  std::vector<CorpusView> views;  // exactly 2: view 0 frontal, view 1 half-profile
  std::string calibration_file; // relative, usually "calibration.yml"; empty: chessboard only
  ChessboardSpec chessboard;
  std::string utterances_file;  // relative, usually "utterances.tsv"
  std::string alignments_dir;   // relative, usually "alignments": <id>.lab and/or <id>.TextGrid
  std::string truth_dir;        // relative, usually "truth"; empty: no ground truth
};

// One line of utterances.tsv.
struct Utterance {
  std::string id;               // [A-Za-z0-9_-]+, unique
  uint32_t first_frame = 0;     // inclusive, corpus frame index
  uint32_t last_frame = 0;      // inclusive
  std::string text;             // the sentence as spoken (UTF-8)
  std::string audio_path;       // relative WAV path, empty when absent
  std::string lab_path;         // relative "alignments/<id>.lab", empty when absent
  std::string textgrid_path;    // relative "alignments/<id>.TextGrid", empty when absent
  uint32_t line = 0;            // line in utterances.tsv (for messages)
  uint32_t frame_count() const { return last_frame - first_frame + 1; }
  double duration_s(double frame_rate_hz) const { return frame_count() / frame_rate_hz; }
};

// One landmark of a .pts file, in pixels of its view.
struct LandmarkPoint {
  float x_px = 0;
  float y_px = 0;
  bool visible = true;          // false: occluded in this view (position is then a guess or the
                                // projection of the hidden point; do not fit to it)
};

// The 68 iBUG points of one frame in one view.
struct FrameLandmarks {
  std::vector<LandmarkPoint> points;   // kIbugLandmarkCount entries, iBUG order
};

// calibration.yml: OpenCV stereo calibration of the two views. Camera 1 = view 0, camera 2 =
// view 1; (R, T) maps view-0 camera coordinates to view-1 camera coordinates: X2 = R * X1 + T (T
// in metres). Matrices are CV_64F: K 3x3, D 1x5 (k1 k2 p1 p2 k3), R 3x3, T 3x1.
struct StereoCalibration {
  cv::Mat K1, D1, K2, D2, R, T;
  cv::Size image_size1, image_size2;
  double rms_px = -1;           // reprojection RMS if the file states it, else -1
};

// One chessboard image pair (paths relative to the corpus root).
struct ChessboardPair {
  std::string view0_path;
  std::string view1_path;
};

// truth/cameras.yml and truth/novel/<name>/camera.yml: a camera with model->camera extrinsics.
struct TruthCamera {
  std::string name;
  double yaw_deg = 0;           // yaw of the camera about the model's +Y axis
  format::Camera camera;        // intrinsics, distortion, R and t (model -> camera)
};

// Articulation of the synthetic subject (its own model, see docs/corpus-format.md), each in [0,1]
// except where noted.
struct Articulation {
  float jaw_open = 0;           // 0 closed, 1 widest (about 18 mm at the incisors)
  float lip_round = 0;          // protrusion and narrowing (u, o, w)
  float lip_spread = 0;         // corners pulled back (i, e)
  float lip_closure = 0;        // lips pressed together (p, b, m) regardless of the jaw
  float tongue_height = 0;      // tip raised towards the alveolar ridge
  float tongue_protrusion = 0;  // tip between the teeth (th)
  float teeth_show = 0;         // upper lip raised / lower lip lowered to show the teeth (f, v, s)
};

// One frame of truth/frames.csv.
struct TruthFrame {
  uint32_t frame = 0;
  // Head pose of the frame: X_world = Ry(yaw) Rx(pitch) Rz(roll) X_model + translation_m.
  double yaw_rad = 0, pitch_rad = 0, roll_rad = 0;
  std::array<double, 3> translation_m{};
  Articulation articulation;
  // The 68 iBUG landmarks in model space (metres, before head motion), iBUG order.
  std::vector<std::array<float, 3>> landmarks_m;
};

// A held-out novel-view sequence (truth/novel_views.tsv).
struct NovelView {
  std::string utterance_id;
  TruthCamera camera;
  std::string frames_dir;       // relative, frames named like the main views (%06d.<ext>)
  uint32_t first_frame = 0;     // corpus frame indices rendered (inclusive)
  uint32_t last_frame = 0;
};

// A problem found while reading or checking (file is relative to the corpus root; line 0: the file
// as a whole).
struct CorpusProblem {
  std::string file;
  uint32_t line = 0;
  std::string message;
  std::string to_string() const;   // "file:line: message" or "file: message"
};

class Corpus {
 public:
  // Reads DIR/manifest.json and the utterance list. Errors: kIoError (no manifest), kJsonParse,
  // kMissingProperty/kInvalidValue (manifest), kUnsupportedVersion (format_version != 1),
  // kInvalidValue (utterances file), each with "file:line" in Error::pointer.
  static format::Error open(const std::string& dir, Corpus* out);
  // A corpus from an already parsed manifest and utterance list (used by the checker to go on past
  // a bad utterance line); the alignment paths of the utterances are discovered on disk.
  static Corpus from_parts(const std::string& dir, CorpusManifest manifest, std::vector<Utterance> utterances);

  const std::string& root() const { return root_; }
  const CorpusManifest& manifest() const { return manifest_; }
  const std::vector<Utterance>& utterances() const { return utterances_; }
  uint32_t frame_count() const { return manifest_.frame_count; }
  uint32_t view_count() const { return static_cast<uint32_t>(manifest_.views.size()); }

  // Absolute-or-root-joined paths of one frame's files (view 0 or 1).
  std::string image_path(uint32_t frame, uint32_t view) const;
  std::string landmarks_path(uint32_t frame, uint32_t view) const;
  std::string path(const std::string& relative) const;   // root joined with a relative path

  // Loads one frame as 8-bit BGR (cv::imread). kIndexOutOfRange for a bad frame/view, kIoError or
  // kImageDecode, kImageSize if it differs from the manifest's size.
  format::Error load_image(uint32_t frame, uint32_t view, cv::Mat* bgr) const;

  // The clean plate of a view (optional): plates/view0.png, plates/view1.png, the same camera's
  // image of the set without the subject, the size of the view's frames. load_plate: as
  // load_image (kIoError when absent).
  std::string plate_path(uint32_t view) const;
  bool has_plate(uint32_t view) const;
  format::Error load_plate(uint32_t view, cv::Mat* bgr) const;

  // Landmarks are optional per frame: has_landmarks says whether the .pts file exists.
  bool has_landmarks(uint32_t frame, uint32_t view) const;
  format::Error load_landmarks(uint32_t frame, uint32_t view, FrameLandmarks* out) const;

  // The utterance's alignment: the .lab if present, else the TextGrid ("phones" tier). Times are
  // seconds from the utterance's first frame.
  format::Error load_alignment(const Utterance& utterance, std::vector<TimedPhoneme>* out) const;

  // calibration.yml (kMissingProperty when the manifest names none).
  format::Error load_calibration(StereoCalibration* out) const;
  // The chessboard pairs, sorted by name (empty when the manifest declares no chessboard).
  std::vector<ChessboardPair> chessboard_pairs() const;

  // Ground truth (synthetic subjects only). has_truth(): the manifest names a truth dir.
  bool has_truth() const { return !manifest_.truth_dir.empty(); }
  // truth/cameras.yml: the true model->camera cameras of view 0 and view 1.
  format::Error load_truth_cameras(std::array<TruthCamera, 2>* out) const;
  // truth/frames.csv, all frames (about 2 KB per frame; call once).
  format::Error load_truth_frames(std::vector<TruthFrame>* out) const;
  // truth/novel_views.tsv and each camera.
  format::Error load_novel_views(std::vector<NovelView>* out) const;
  std::string novel_image_path(const NovelView& view, uint32_t frame) const;

 private:
  std::string root_;
  CorpusManifest manifest_;
  std::vector<Utterance> utterances_;
};

// Parses one iBUG .pts file ("version: 1", "n_points: 68", "{", one "x y" or "x y visible" line per
// point (visible 0 or 1; absent = 1), "}"). Coordinates are pixels in the Facet convention of
// asset.h (top-left pixel centre at (0.5, 0.5)). `source_name` names the file in error pointers
// ("name:line"). Thread safety: reentrant.
format::Error parse_pts(std::string_view text, std::string_view source_name, FrameLandmarks* out);
std::string write_pts(const FrameLandmarks& landmarks);

// The stereo baseline |T| (metres) a face rig can have: [kMinBaseline_m, kMaxBaseline_m]. The
// exporter's geometry is in metres; a T in millimetres (OpenCV calibrates in the units of the
// board's square) makes a head a thousand times too large.
constexpr double kMinBaseline_m = 0.01;
constexpr double kMaxBaseline_m = 10.0;
// "" when |T| = baseline_m is a face rig's, else what is wrong ("|T| = 0 ...", "... millimetres?").
std::string baseline_problem(double baseline_m);

// Parses calibration.yml text (cv::FileStorage YAML) / a camera.yml of truth/.
format::Error parse_calibration_yml(const std::string& path, StereoCalibration* out);
format::Error parse_truth_camera_yml(const std::string& path, TruthCamera* out);

// Whether `symbol` belongs to the phoneme set of `language` ("sil" always does). The espeak-ng
// lists are those espeak-ng 1.51 emits for voices en and cmn-latn-pinyin.
bool is_known_phoneme(PhonemeSet set, const std::string& language, const std::string& symbol);
const char* phoneme_set_name(PhonemeSet set);   // "espeak-ng", "arpabet"

// The corpus checker behind `facet-corpus check DIR`: reads every file and collects every problem
// (missing or extra frames, views that disagree in count or size, malformed .pts/.lab/TextGrid,
// overlapping or unsorted intervals, alignments past the last frame, unknown phoneme symbols,
// calibration that does not parse, ...). Returns 0 clean, 1 problems, 2 unreadable (no usable
// manifest or utterance list). `progress` (may be null) is called with frames checked so far.
struct CheckOptions {
  bool decode_images = true;       // decode every frame to verify its size (else header only)
  uint32_t max_problems = 10000;   // stop collecting after this many
};
int check_corpus(const std::string& dir, const CheckOptions& options,
                 std::vector<CorpusProblem>* problems,
                 void (*progress)(uint32_t done, uint32_t total, void* user) = nullptr,
                 void* progress_user = nullptr);

}  // namespace facet::exporter
