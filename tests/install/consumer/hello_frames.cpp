// hello_frames: loads a Facet avatar, plans "hello world" and writes three PNG frames, each at
// another head pose and another moment of the utterance. Uses only the installed package.
//
//   hello_frames <asset.glb> <output-dir>
//
// With facet::text in the package the phonemes and their timing come from espeak-ng; without it,
// from a fixed list of timed phonemes (espeak-ng's symbols for "hello world").
#include <cstdio>
#include <string>
#include <vector>

#include "facet/facet.hpp"
#include "facet/format/image_codec.h"
#ifdef HELLO_FRAMES_WITH_TEXT
#include "facet/text.h"
#endif

namespace {

std::vector<facet::TimedPhoneme> hello_world_phonemes() {
#ifdef HELLO_FRAMES_WITH_TEXT
  facet::text::Speech speech;
  const facet::format::Error e = facet::text::speak("hello world", facet::text::kVoiceEnglish, &speech);
  if (e.ok() && !speech.phonemes.empty()) {
    std::printf("phonemes from espeak-ng: %zu over %.2f s\n", speech.phonemes.size(), speech.duration_s());
    return speech.phonemes;
  }
  std::fprintf(stderr, "text front-end failed (%s); using the fixed phoneme list\n", e.message.c_str());
#endif
  const char* symbols[] = {"sil", "h", "@", "l", "oU", "w", "3:", "l", "d", "sil"};
  const double durations_s[] = {0.20, 0.06, 0.05, 0.07, 0.18, 0.07, 0.15, 0.08, 0.06, 0.20};
  std::vector<facet::TimedPhoneme> out;
  double t = 0.0;
  for (int i = 0; i < 10; ++i) {
    out.push_back({symbols[i], t, t + durations_s[i]});
    t += durations_s[i];
  }
  return out;
}

bool write_file(const std::string& path, const std::vector<uint8_t>& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: hello_frames <asset.glb> <output-dir>\n");
    return 2;
  }
  facet::Avatar avatar;
  const facet::Error load = facet::Avatar::load_file(argv[1], &avatar);
  if (!load.ok()) {
    std::fprintf(stderr, "%s: %s: %s\n", argv[1], facet::status_name(load.status), load.message.c_str());
    return 1;
  }
  facet::Trajectory trajectory;
  const facet::Error plan = facet::plan_trajectory(avatar, hello_world_phonemes(), {}, &trajectory);
  if (!plan.ok()) {
    std::fprintf(stderr, "plan: %s\n", plan.message.c_str());
    return 1;
  }
  for (const std::string& w : trajectory.warnings()) std::printf("warning: %s\n", w.c_str());

  facet::Workspace workspace(avatar);
  std::vector<float> params(avatar.parameter_count());
  const facet::Camera camera = avatar.capture_camera(0);
  std::vector<uint8_t> rgb(size_t{camera.width_px} * camera.height_px * 3);
  // Three poses: frontal, turned towards the half-profile camera, and turned and tilted the
  // other way; each at another moment of the utterance.
  const facet::Pose poses[3] = {{0.0f, 0.0f, 0.0f}, {-0.35f, 0.05f, 0.0f}, {0.2f, -0.08f, 0.05f}};
  const double fractions[3] = {0.3, 0.5, 0.7};
  for (int i = 0; i < 3; ++i) {
    const double t = fractions[i] * trajectory.duration_s();
    if (trajectory.sample(t, params) != facet::Status::kOk) {
      std::fprintf(stderr, "sample at %.3f s failed\n", t);
      return 1;
    }
    facet::SynthesizeJob job;
    job.avatar = &avatar;
    job.shape = facet::Span<const float>(params.data(), avatar.shape_mode_count());
    job.texture = facet::Span<const float>(params.data() + avatar.shape_mode_count(), avatar.prototype_count());
    job.pose = poses[i];
    job.camera = camera;
    job.workspace = workspace.bytes();
    job.pixels = rgb;
    if (job.Run() != facet::Status::kOk) {
      std::fprintf(stderr, "synthesize frame %d: %s\n", i, job.error);
      return 1;
    }
    std::vector<uint8_t> png;
    const facet::format::Error enc = facet::format::encode_png(rgb.data(), camera.width_px, camera.height_px, 3, &png);
    const std::string path = std::string(argv[2]) + "/frame_" + std::to_string(i) + ".png";
    if (!enc.ok() || !write_file(path, png)) {
      std::fprintf(stderr, "%s: cannot write\n", path.c_str());
      return 1;
    }
    std::printf("%s: t = %.3f s, yaw %.2f rad, %ux%u\n", path.c_str(), t, static_cast<double>(poses[i].yaw_rad),
                camera.width_px, camera.height_px);
  }
  return 0;
}
