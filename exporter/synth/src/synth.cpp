// synthesize_corpus (facet/exporter/synth.h): speaks the sentences with espeak-ng, drives the
// articulation model with the phoneme timings, renders both views frame by frame on a pool of
// threads, and writes every file of the corpus format (docs/corpus-format.md) exactly as
// facet::corpus reads it.
#include "facet/exporter/synth.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "articulation.h"
#include "chessboard.h"
#include "facet/exporter/corpus.h"
#include "facet/text.h"
#include "head_model.h"
#include "random.h"
#include "scene.h"
#include "sentences.h"
#include "speech.h"
#include "skin_texture.h"

namespace facet::exporter {
namespace {

using format::Error;
using format::ErrorCode;
using synth::Vec3;
namespace fs = std::filesystem;

constexpr double kHalfProfileYawDeg = 45.0;
constexpr double kVisibilityTolerance_m = 0.005;
constexpr double kGrazingTolerance_m = 0.012;
const std::vector<int> kPngParams = {cv::IMWRITE_PNG_COMPRESSION, 1};
const std::vector<int> kJpegParams = {cv::IMWRITE_JPEG_QUALITY, 95};

// Encodes and writes one BGR frame as options.image_format says.
bool write_image(const std::string& path, int width, int height, const uint8_t* bgr, bool png) {
  const cv::Mat img(height, width, CV_8UC3, const_cast<uint8_t*>(bgr));
  std::vector<uint8_t> bytes;
  try {
    if (!cv::imencode(png ? ".png" : ".jpg", img, bytes, png ? kPngParams : kJpegParams)) return false;
  } catch (const cv::Exception&) {
    return false;
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

struct Plan {
  std::string id, text, audio;
  uint32_t first = 0, last = 0;
  text::Speech speech;
  std::vector<TimedPhoneme> phones;   // clipped to the utterance's frames
  double jaw_scale = 1.0;
};

bool write_bytes(const std::string& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return false;
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  return static_cast<bool>(out);
}
bool write_text(const std::string& path, const std::string& s) { return write_bytes(path, s.data(), s.size()); }

std::string frame_name(uint32_t frame, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06u.%s", frame, ext);
  return buf;
}

// OpenCV FileStorage-compatible YAML of a matrix (the reader parses it with cv::FileStorage).
std::string yml_matrix(const char* name, int rows, int cols, const double* v) {
  std::string s = std::string(name) + ": !!opencv-matrix\n   rows: " + std::to_string(rows) +
                  "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ ";
  char buf[40];
  for (int i = 0; i < rows * cols; ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", v[i]);
    s += buf;
    s += i + 1 < rows * cols ? ", " : " ]\n";
  }
  return s;
}

void camera_arrays(const synth::PinholeCamera& c, double pixel_shift, double K[9], double R[9], double t[3]) {
  const double k[9] = {c.fx, 0, c.cx + pixel_shift, 0, c.fy, c.cy + pixel_shift, 0, 0, 1};
  std::copy(k, k + 9, K);
  std::copy(c.R.m, c.R.m + 9, R);
  t[0] = c.t.x;
  t[1] = c.t.y;
  t[2] = c.t.z;
}

std::string truth_camera_yml(const synth::PinholeCamera& c, const std::string& name, double yaw_deg) {
  double K[9], R[9], t[3];
  camera_arrays(c, 0.0, K, R, t);
  const double D[5] = {0, 0, 0, 0, 0};
  char buf[160];
  std::string s = "%YAML:1.0\n---\n";
  s += "# Facet pixel convention (pixel centres at i + 0.5); X_cam = R X_world + t, world = model at rest pose.\n";
  s += "name: \"" + name + "\"\n";
  std::snprintf(buf, sizeof buf, "yaw_deg: %.6f\nimage_size: [ %d, %d ]\n", yaw_deg, c.width, c.height);
  s += buf;
  s += yml_matrix("K", 3, 3, K) + yml_matrix("D", 1, 5, D) + yml_matrix("R", 3, 3, R) + yml_matrix("t", 3, 1, t);
  return s;
}

std::string calibration_yml(const synth::PinholeCamera& c0, const synth::PinholeCamera& c1) {
  // OpenCV pixel convention (pixel centres at integers): cx, cy half a pixel smaller.
  double K1[9], R0[9], t0[3], K2[9], R1[9], t1[3];
  camera_arrays(c0, -0.5, K1, R0, t0);
  camera_arrays(c1, -0.5, K2, R1, t1);
  const synth::Mat3 R = c1.R * c0.R.transposed();
  const Vec3 T = c1.t - R * c0.t;
  const double D[5] = {0, 0, 0, 0, 0}, Tv[3] = {T.x, T.y, T.z};
  std::string s = "%YAML:1.0\n---\n";
  s += "# Stereo calibration of the synthetic subject's cameras (exact). OpenCV conventions:\n";
  s += "# pixel centres at integers, X2 = R * X1 + T (metres), camera 1 = view 0, camera 2 = view 1.\n";
  char buf[120];
  std::snprintf(buf, sizeof buf, "image_size1: [ %d, %d ]\nimage_size2: [ %d, %d ]\n", c0.width, c0.height, c1.width,
                c1.height);
  s += buf;
  s += yml_matrix("K1", 3, 3, K1) + yml_matrix("D1", 1, 5, D) + yml_matrix("K2", 3, 3, K2) + yml_matrix("D2", 1, 5, D);
  s += yml_matrix("R", 3, 3, R.m) + yml_matrix("T", 3, 1, Tv);
  return s;
}

// Everything one worker thread needs to render frames.
struct Shared {
  const SynthOptions* opt;
  const synth::HeadModel* model;
  const synth::Texture* atlas;
  const synth::HeadMotion* motion;
  std::array<synth::PinholeCamera, 2> cams;
  std::array<std::vector<uint8_t>, 2> backdrops;
  std::array<std::array<double, 17>, 2> contour_hints{};   // jaw-outline parameters at rest, per view
  std::string root;
};

// One rendered frame of one camera: image written, landmarks returned.
struct ViewResult {
  std::array<double, 68 * 2> px{};
  std::array<bool, 68> visible{};
};

class Worker {
 public:
  explicit Worker(const Shared& s) : s_(s), renderer_(*s.model, *s.atlas) {}

  // Poses and deforms the head for (articulation, pose).
  void pose(const Articulation& a, const synth::HeadPose& p) {
    s_.model->deform(a, &model_pos_);
    const synth::Mat3 R = p.rotation();
    world_.resize(model_pos_.size());
    for (size_t i = 0; i < model_pos_.size(); ++i) world_[i] = R * model_pos_[i] + p.translation;
    synth::vertex_normals(world_, *s_.model, &normals_);
    articulation_ = a;
    pose_ = p;
  }

  // Renders with `cam`, writes the PNG, computes the landmarks; false on a write failure.
  bool render(const synth::PinholeCamera& cam, const std::vector<uint8_t>& backdrop, const std::string& image_path,
              const std::array<double, 17>* contour_hint,
              ViewResult* lm, std::array<Vec3, 68>* model_landmarks) {
    bgr_.resize(static_cast<size_t>(cam.width) * cam.height * 3);
    renderer_.render(world_, normals_, cam, backdrop, &bgr_);
    const bool ok = write_image(image_path, cam.width, cam.height, bgr_.data(), s_.opt->image_format == "png");
    if (lm) {
      const synth::Mat3 R = pose_.rotation();
      const Vec3 eye_model = R.transposed() * (cam.centre() - pose_.translation);
      std::array<Vec3, 68> L;
      s_.model->landmarks(articulation_, eye_model, &L, contour_hint);
      for (int k = 0; k < 68; ++k) {
        const Vec3 w = R * L[k] + pose_.translation;
        double x = 0, y = 0, z = 0;
        synth::project(cam, w, &x, &y, &z);
        lm->px[2 * k] = x;
        lm->px[2 * k + 1] = y;
        // Points on an occluding contour (the jaw outline) or an edge (the inner lip rims) are
        // grazed by their viewing ray, so the surface beside them is legitimately a little
        // nearer: they are hidden only when something clearly in front covers them.
        const bool grazing = k <= 16 || k >= 60;
        const float zb = renderer_.depth_at(static_cast<float>(x), static_cast<float>(y));
        lm->visible[k] = !(z > zb + (grazing ? kGrazingTolerance_m : kVisibilityTolerance_m));
      }
      if (model_landmarks) *model_landmarks = L;
    }
    return ok;
  }

 private:
  const Shared& s_;
  synth::ViewRenderer renderer_;
  std::vector<Vec3> model_pos_, world_, normals_;
  std::vector<uint8_t> bgr_;
  Articulation articulation_;
  synth::HeadPose pose_;
};

std::string pts_text(const ViewResult& r, uint64_t seed, uint32_t frame, uint32_t view, double sigma) {
  synth::SplitMix rng(seed * 0x9E3779B97F4A7C15ull ^ (static_cast<uint64_t>(frame) * 2 + view + 1) * 0xBF58476D1CE4E5B9ull);
  FrameLandmarks lm;
  lm.points.resize(68);
  for (int k = 0; k < 68; ++k) {
    const double nx = rng.gaussian(), ny = rng.gaussian();
    lm.points[k].x_px = static_cast<float>(r.px[2 * k] + sigma * nx);
    lm.points[k].y_px = static_cast<float>(r.px[2 * k + 1] + sigma * ny);
    lm.points[k].visible = r.visible[k];
  }
  return write_pts(lm);
}

std::string truth_row(uint32_t frame, const synth::HeadPose& p, const Articulation& a, const std::array<Vec3, 68>& L) {
  std::string s;
  s.reserve(2600);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", frame, p.yaw, p.pitch, p.roll, p.translation.x,
                p.translation.y, p.translation.z);
  s += buf;
  const float ch[7] = {a.jaw_open, a.lip_round, a.lip_spread, a.lip_closure, a.tongue_height, a.tongue_protrusion,
                       a.teeth_show};
  for (float v : ch) {
    std::snprintf(buf, sizeof buf, ",%.6g", static_cast<double>(v));
    s += buf;
  }
  for (const Vec3& q : L) {
    std::snprintf(buf, sizeof buf, ",%.7g,%.7g,%.7g", q.x, q.y, q.z);
    s += buf;
  }
  return s + "\n";
}

Error validate(const SynthOptions& o) {
  auto bad = [](const std::string& m) { return Error::make(ErrorCode::kInvalidArgument, m); };
  if (o.out_dir.empty()) return bad("no output directory given");
  if (o.sentences < 1 || o.sentences > 5000) return bad("sentences must be in 1..5000");
  if (o.language != "en" && o.language != "cmn") return bad("language must be \"en\" or \"cmn\", not \"" + o.language + "\"");
  if (o.width_px < 64 || o.height_px < 48 || o.width_px > 4096 || o.height_px > 4096)
    return bad("image size must be within 64x48 .. 4096x4096");
  if (!(o.frame_rate_hz >= 5 && o.frame_rate_hz <= 120)) return bad("frame rate must be in 5..120 Hz");
  if (!(o.landmark_noise_px >= 0 && o.landmark_noise_px <= 20)) return bad("landmark noise must be in 0..20 px");
  if (o.threads > 256) return bad("threads must be at most 256");
  if (o.novel_view_utterances > o.sentences) return bad("more novel-view utterances than sentences");
  for (size_t i = 0; i < o.novel_yaws_deg.size(); ++i) {
    const double y = o.novel_yaws_deg[i];
    if (!(y > -90 && y < 90)) return bad("novel-view yaws must be in (-90, 90) degrees");
    for (size_t j = 0; j < i; ++j)
      if (std::lround(o.novel_yaws_deg[j]) == std::lround(y)) return bad("novel-view yaws must differ by whole degrees");
  }
  if (o.image_format != "png" && o.image_format != "jpg") return bad("image format must be \"png\" or \"jpg\"");
  if (o.chessboard_poses > 200) return bad("chessboard poses must be at most 200");
  for (const std::string& t : o.texts)
    if (t.empty() || t.find('\t') != std::string::npos || t.find('\n') != std::string::npos)
      return bad("sentences must be non-empty single lines without tabs");
  return Error{};
}

// Runs fn(i, thread) for i in [0, n) on `threads` threads (work stealing by an atomic counter).
template <typename Fn>
void parallel_for(uint32_t n, uint32_t threads, Fn fn) {
  std::atomic<uint32_t> next{0};
  auto body = [&](uint32_t thread) {
    for (uint32_t i = next++; i < n; i = next++) fn(i, thread);
  };
  std::vector<std::thread> pool;
  for (uint32_t k = 1; k < threads; ++k) pool.emplace_back(body, k);
  body(0);
  for (auto& t : pool) t.join();
}

}  // namespace

Error synthesize_corpus(const SynthOptions& opt, SynthReport* report) {
  const auto start = std::chrono::steady_clock::now();
  if (Error e = validate(opt); !e.ok()) return e;
  const uint32_t threads = opt.threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : opt.threads;
  const std::string root = opt.out_dir;
  const char* ext = opt.image_format == "png" ? "png" : "jpg";
  auto say = [&opt](const char* fmt, auto... args) {
    if (!opt.progress) return;
    std::fprintf(stderr, fmt, args...);
    std::fflush(stderr);
  };

  // Folders: the corpus parts are emptied first.
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec || !fs::is_directory(root)) return Error::make(ErrorCode::kIoError, "cannot create the output directory", root);
  for (const char* d : {"frames", "landmarks", "alignments", "audio", "chessboard", "truth", "plates"}) fs::remove_all(fs::path(root) / d, ec);
  for (const char* d : {"frames/view0", "frames/view1", "landmarks/view0", "landmarks/view1", "alignments", "audio",
                        "chessboard/view0", "chessboard/view1", "truth/novel", "plates"}) {
    fs::create_directories(fs::path(root) / d, ec);
    if (ec) return Error::make(ErrorCode::kIoError, "cannot create " + std::string(d), root);
  }
  auto at = [&root](const std::string& rel) { return (fs::path(root) / rel).string(); };

  // The subject and its atlas (built while espeak-ng speaks).
  synth::HeadModel model(opt.seed);
  synth::Texture atlas;
  std::thread atlas_thread([&] {
    atlas = synth::make_head_atlas(model, opt.seed, static_cast<int>(std::max(1u, threads - 1)));
    atlas.build_mips();
  });

  // Sentences: built-in ones in a seed-dependent order, repeated when more are asked for.
  std::vector<std::string> pool = opt.texts;
  const bool mandarin = opt.language == "cmn";
  if (pool.empty()) {
    pool = mandarin ? synth::mandarin_sentences() : synth::english_sentences();
    synth::SplitMix rng(opt.seed * 0x94D049BB133111EBull + 3);
    for (size_t i = pool.size(); i > 1; --i) std::swap(pool[i - 1], pool[static_cast<size_t>(rng.next() % i)]);
  }
  std::vector<Plan> plans(opt.sentences);
  synth::SplitMix vary(opt.seed * 0x2545F4914F6CDD1Dull + 7);
  std::vector<std::string> texts;
  std::vector<text::SpeakOptions> speak_options;
  for (uint32_t u = 0; u < opt.sentences; ++u) {
    Plan& p = plans[u];
    char id[32];
    std::snprintf(id, sizeof id, "utt%03u", u + 1);
    p.id = id;
    p.text = pool[u % pool.size()];
    text::SpeakOptions so;
    so.rate_wpm = 150 + static_cast<int>(vary.next() % 26);
    so.pitch = 40 + static_cast<int>(vary.next() % 21);
    p.jaw_scale = 0.9 + 0.2 * vary.uniform();
    texts.push_back(p.text);
    speak_options.push_back(so);
  }
  std::vector<text::Speech> speech;
  const Error spoken = synth::speak_fresh(texts, mandarin ? text::kVoiceMandarin : text::kVoiceEnglish, speak_options,
                                          opt.progress, &speech);
  if (!spoken.ok()) {
    atlas_thread.join();
    return Error::make(ErrorCode::kInternal, "espeak-ng failed: " + spoken.message);
  }
  uint32_t frame = 0;
  double speech_s = 0;
  for (uint32_t u = 0; u < opt.sentences; ++u) {
    Plan& p = plans[u];
    p.speech = std::move(speech[u]);
    // Frames: round the duration to whole frames; the audio is cut or padded to exactly that.
    const uint32_t n = std::max<uint32_t>(1, static_cast<uint32_t>(std::lround(p.speech.duration_s() * opt.frame_rate_hz)));
    const double dur = n / opt.frame_rate_hz;
    p.speech.samples.resize(static_cast<size_t>(std::lround(dur * p.speech.sample_rate_hz)), 0);
    for (const TimedPhoneme& ph : p.speech.phonemes) {
      if (ph.start_s >= dur) break;
      TimedPhoneme c = ph;
      c.end_s = std::min(c.end_s, dur);
      if (c.end_s > c.start_s) p.phones.push_back(c);
    }
    if (!p.phones.empty()) p.phones.back().end_s = dur;
    p.first = frame;
    p.last = frame + n - 1;
    p.audio = "audio/" + p.id + ".wav";
    frame += n;
    speech_s += dur;
  }
  atlas_thread.join();
  const uint32_t frame_count = frame;
  const double fps = opt.frame_rate_hz;

  // Text files: utterances, alignments, audio.
  std::string utt = "id\tfirst_frame\tlast_frame\taudio\ttext\n";
  for (const Plan& p : plans) {
    utt += p.id + "\t" + std::to_string(p.first) + "\t" + std::to_string(p.last) + "\t" + p.audio + "\t" + p.text + "\n";
    const double dur = (p.last - p.first + 1) / fps;
    const std::vector<uint8_t> wav = text::encode_wav(p.speech.samples, p.speech.sample_rate_hz);
    if (!write_text(at("alignments/" + p.id + ".lab"), write_htk_lab(p.phones)) ||
        !write_text(at("alignments/" + p.id + ".TextGrid"), write_textgrid(p.phones, dur)) ||
        !write_bytes(at(p.audio), wav.data(), wav.size()))
      return Error::make(ErrorCode::kIoError, "cannot write the files of utterance " + p.id, root);
  }
  if (!write_text(at("utterances.tsv"), utt)) return Error::make(ErrorCode::kIoError, "cannot write", at("utterances.tsv"));

  // Cameras and calibration.
  Shared shared;
  shared.opt = &opt;
  shared.model = &model;
  shared.atlas = &atlas;
  const synth::HeadMotion motion(opt.seed);
  shared.motion = &motion;
  const int W = static_cast<int>(opt.width_px), H = static_cast<int>(opt.height_px);
  shared.cams = {synth::orbit_camera(0.0, W, H), synth::orbit_camera(kHalfProfileYawDeg, W, H)};
  for (size_t v = 0; v < 2; ++v) {
    shared.backdrops[v] = synth::make_backdrop(W, H, static_cast<int>(v), opt.seed);
    // The clean plate: the same camera's view of the set without the subject (lossless).
    std::vector<uint8_t> plate_bgr(shared.backdrops[v].size());
    for (size_t k = 0; k + 2 < plate_bgr.size(); k += 3)
      plate_bgr[k] = shared.backdrops[v][k + 2], plate_bgr[k + 1] = shared.backdrops[v][k + 1], plate_bgr[k + 2] = shared.backdrops[v][k];
    if (!write_image(at("plates/view" + std::to_string(v) + ".png"), W, H, plate_bgr.data(), true))
      return Error::make(ErrorCode::kIoError, "cannot write the clean plate of view " + std::to_string(v), root);
    std::array<Vec3, 68> rest;
    model.landmarks(Articulation{}, shared.cams[v].centre(), &rest, nullptr, &shared.contour_hints[v]);
  }
  shared.root = root;
  if (!write_text(at("calibration.yml"), calibration_yml(shared.cams[0], shared.cams[1])) ||
      !write_text(at("truth/camera_view0.yml"), truth_camera_yml(shared.cams[0], "frontal", 0.0)) ||
      !write_text(at("truth/camera_view1.yml"), truth_camera_yml(shared.cams[1], "half_profile", kHalfProfileYawDeg)))
    return Error::make(ErrorCode::kIoError, "cannot write the calibration files", root);

  // Chessboard pairs.
  const std::vector<synth::BoardPose> boards = synth::board_poses(opt.chessboard_poses, 0.5 * kHalfProfileYawDeg, opt.seed);
  std::atomic<bool> failed{false};
  parallel_for(static_cast<uint32_t>(boards.size()) * 2, threads, [&](uint32_t i, uint32_t) {
    const uint32_t b = i / 2, v = i % 2;
    std::vector<uint8_t> img;
    synth::render_board(shared.cams[v], boards[b], &img);
    char name[32];
    std::snprintf(name, sizeof name, "chessboard/view%u/%02u.%s", v, b + 1, ext);
    if (!write_image(at(name), W, H, img.data(), opt.image_format == "png")) failed = true;
  });
  if (failed) return Error::make(ErrorCode::kIoError, "cannot write the chessboard images", root);
  if (boards.empty()) fs::remove_all(fs::path(root) / "chessboard", ec);

  // Per-frame work list: the corpus frames, then the novel views of the last utterances.
  struct NovelJob {
    const Plan* plan;
    double yaw;
    synth::PinholeCamera cam;
    std::string dir;
  };
  std::vector<NovelJob> novel;
  std::string novel_tsv = "utterance\tyaw_deg\tcamera\tframes\tfirst_frame\tlast_frame\n";
  for (uint32_t u = opt.sentences - opt.novel_view_utterances; u < opt.sentences; ++u)
    for (double yaw : opt.novel_yaws_deg) {
      NovelJob j;
      j.plan = &plans[u];
      j.yaw = yaw;
      j.cam = synth::orbit_camera(yaw, W, H);
      char name[64];
      std::snprintf(name, sizeof name, "truth/novel/%s_yaw%d", plans[u].id.c_str(), static_cast<int>(std::lround(yaw)));
      j.dir = name;
      fs::create_directories(at(j.dir), ec);
      char yaw_text[32];
      std::snprintf(yaw_text, sizeof yaw_text, "%.6g", yaw);
      if (ec || !write_text(at(j.dir + "/camera.yml"), truth_camera_yml(j.cam, "novel_" + std::string(yaw_text), yaw)))
        return Error::make(ErrorCode::kIoError, "cannot write", at(j.dir));
      novel_tsv += plans[u].id + "\t" + yaw_text + "\t" + j.dir + "/camera.yml\t" + j.dir + "\t" +
                   std::to_string(plans[u].first) + "\t" + std::to_string(plans[u].last) + "\n";
      novel.push_back(j);
    }
  if (!write_text(at("truth/novel_views.tsv"), novel_tsv)) return Error::make(ErrorCode::kIoError, "cannot write truth/novel_views.tsv", root);

  // Which utterance each frame belongs to, and its articulation track.
  std::vector<uint32_t> frame_utt(frame_count);
  std::vector<synth::ArticulationTrack> tracks;
  tracks.reserve(plans.size());
  for (uint32_t u = 0; u < plans.size(); ++u) {
    tracks.emplace_back(plans[u].phones, plans[u].jaw_scale);
    for (uint32_t f = plans[u].first; f <= plans[u].last; ++f) frame_utt[f] = u;
  }
  uint32_t novel_frames = 0;
  std::vector<uint32_t> novel_offset;
  for (const NovelJob& j : novel) {
    novel_offset.push_back(novel_frames);
    novel_frames += j.plan->last - j.plan->first + 1;
  }
  const uint32_t total = frame_count + novel_frames;
  std::vector<std::string> truth_rows(frame_count);
  std::atomic<uint32_t> done{0};
  std::mutex say_mutex;
  const bool progress_tty = ::isatty(STDERR_FILENO) != 0;
  std::vector<std::unique_ptr<Worker>> workers;
  for (uint32_t k = 0; k < threads; ++k) workers.push_back(std::make_unique<Worker>(shared));
  auto state = [&](uint32_t f, Articulation* a, synth::HeadPose* p) {
    const Plan& plan = plans[frame_utt[f]];
    *a = tracks[frame_utt[f]].at((f - plan.first) / fps);
    *p = motion.at(f / fps);
  };
  auto job = [&](uint32_t i, uint32_t thread) {
    Worker* w = workers[thread].get();
    Articulation a;
    synth::HeadPose pose;
    if (i < frame_count) {
      const uint32_t f = i;
      state(f, &a, &pose);
      w->pose(a, pose);
      std::array<Vec3, 68> L0;
      for (uint32_t v = 0; v < 2; ++v) {
        ViewResult r;
        const std::string img = at("frames/view" + std::to_string(v) + "/" + frame_name(f, ext));
        if (!w->render(shared.cams[v], shared.backdrops[v], img, &shared.contour_hints[v], &r, v == 0 ? &L0 : nullptr))
          failed = true;
        if (!write_text(at("landmarks/view" + std::to_string(v) + "/" + frame_name(f, "pts")),
                        pts_text(r, opt.seed, f, v, opt.landmark_noise_px)))
          failed = true;
      }
      truth_rows[f] = truth_row(f, pose, a, L0);
    } else {
      const uint32_t k = i - frame_count;
      size_t j = static_cast<size_t>(std::upper_bound(novel_offset.begin(), novel_offset.end(), k) - novel_offset.begin()) - 1;
      const NovelJob& nj = novel[j];
      const uint32_t f = nj.plan->first + (k - novel_offset[j]);
      state(f, &a, &pose);
      w->pose(a, pose);
      // The backdrop of the frontal view (a novel camera sees the same wall).
      if (!w->render(nj.cam, shared.backdrops[0], at(nj.dir + "/" + frame_name(f, ext)), nullptr, nullptr, nullptr))
        failed = true;
    }
    const uint32_t d = ++done;
    // On a terminal one line rewritten in place; in a log a line per tenth of the frames.
    if (opt.progress && (d == total || (progress_tty ? d % 50 == 0 : d % std::max(1u, total / 10) == 0))) {
      std::lock_guard<std::mutex> lock(say_mutex);
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, progress_tty ? "\rsynth: rendered %u/%u frames (%.1f s)" : "synth: rendered %u/%u frames (%.1f s)\n",
                   d, total, el);
      std::fflush(stderr);
    }
  };
  parallel_for(total, threads, job);
  if (progress_tty) say("\n");
  if (failed) return Error::make(ErrorCode::kIoError, "cannot write frames or landmarks", root);

  // Truth table and manifest last: a corpus with a manifest is complete.
  {
    std::string csv = "frame,yaw_rad,pitch_rad,roll_rad,tx_m,ty_m,tz_m,jaw_open,lip_round,lip_spread,lip_closure,"
                      "tongue_height,tongue_protrusion,teeth_show";
    for (int k = 0; k < 68; ++k) csv += ",x" + std::to_string(k) + ",y" + std::to_string(k) + ",z" + std::to_string(k);
    csv += "\n";
    for (const std::string& r : truth_rows) csv += r;
    if (!write_text(at("truth/frames.csv"), csv)) return Error::make(ErrorCode::kIoError, "cannot write truth/frames.csv", root);
  }
  std::ostringstream m;
  m << "{\n"
    << "  \"format\": \"facet-corpus\",\n"
    << "  \"format_version\": " << kCorpusFormatVersion << ",\n"
    << "  \"subject\": \"synthetic-" << opt.seed << "\",\n"
    << "  \"generator\": \"facet-corpus synth " << kSynthVersion << " (seed " << opt.seed << ")\",\n"
    << "  \"frame_rate_hz\": " << fps << ",\n"
    << "  \"frame_count\": " << frame_count << ",\n"
    << "  \"image_format\": \"" << ext << "\",\n"
    << "  \"language\": \"" << opt.language << "\",\n"
    << "  \"landmark_markup\": \"ibug68\",\n"
    << "  \"phoneme_set\": \"espeak-ng\",\n"
    << "  \"views\": [\n"
    << "    {\"name\": \"frontal\", \"frames\": \"frames/view0\", \"landmarks\": \"landmarks/view0\", \"width_px\": " << W
    << ", \"height_px\": " << H << ", \"yaw_deg\": 0},\n"
    << "    {\"name\": \"half_profile\", \"frames\": \"frames/view1\", \"landmarks\": \"landmarks/view1\", \"width_px\": "
    << W << ", \"height_px\": " << H << ", \"yaw_deg\": " << kHalfProfileYawDeg << "}\n"
    << "  ],\n"
    << "  \"calibration\": \"calibration.yml\",\n";
  if (!boards.empty())
    m << "  \"chessboard\": {\"dir\": \"chessboard\", \"inner_corners\": [" << synth::kBoardInnerCols << ", "
      << synth::kBoardInnerRows << "], \"square_m\": " << synth::kBoardSquare_m << "},\n";
  m << "  \"utterances\": \"utterances.tsv\",\n"
    << "  \"alignments\": \"alignments\",\n"
    << "  \"truth\": \"truth\"\n"
    << "}\n";
  if (!write_text(at("manifest.json"), m.str())) return Error::make(ErrorCode::kIoError, "cannot write manifest.json", root);

  if (report) {
    report->frames = frame_count;
    report->utterances = opt.sentences;
    report->speech_s = speech_s;
    report->elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return Error{};
}

}  // namespace facet::exporter
