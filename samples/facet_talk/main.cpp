// facet-talk: an avatar says a sentence. Text -> espeak-ng speech and timed phonemes (facet::text)
// -> a trajectory (facet::plan_trajectory) -> every frame synthesized on the CPU
// (facet::SynthesizeJob) at the capture camera resized to --size, the head turning from yaw0 to
// yaw1 -> an mp4 with the speech audio (through the ffmpeg program) or a folder of PNG frames,
// plus a contact sheet; optionally the utterance as a glTF morph-weight animation (--gltf).
//
//   facet-talk subject.glb --text "Hello there." --pose "0:30" -o hello.mp4
//   facet-talk subject.glb --language cmn --text "ni3 hao3" -o nihao_frames
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <system_error>
#include <thread>
#include <vector>

#include "contact_sheet.h"
#include "facet/facet.hpp"
#include "facet/text.h"
#include "frame_sink.h"
#include "output_camera.h"
#include "portable_animation.h"
#include "talk_options.h"

namespace {

using facet::samples::TalkOptions;
constexpr double kPi = 3.14159265358979323846;

int fail(const std::string& message) {
  std::fprintf(stderr, "facet-talk: %s\n", message.c_str());
  return 1;
}

// Explains an Avatar load failure in terms of what the user gave us.
std::string load_problem(const std::string& path, const facet::Error& err) {
  // Avatar::load_file's messages start with "PATH: "; the lines below name the path themselves.
  const std::string prefix = path + ": ";
  const std::string why = err.message.compare(0, prefix.size(), prefix) == 0 ? err.message.substr(prefix.size()) : err.message;
  switch (err.status) {
    case facet::Status::kIoError:
      return "cannot read " + path + ": " + why;
    case facet::Status::kParseError:
      return path + " is not a Facet asset (a .glb with the FACET_talking_head extension): " + why;
    case facet::Status::kInvalidAsset:
      return path + " is a Facet asset that does not validate:\n" + why;
    default:
      return "cannot load " + path + ": " + why;
  }
}

// One summary line for the phonemes the avatar does not know (they are spoken as silence).
void report_unknown_phonemes(const facet::Trajectory& traj) {
  if (traj.warnings().empty()) return;
  std::fprintf(stderr, "facet-talk: %zu phoneme(s) are not in the avatar's inventory and play as silence",
               traj.warnings().size());
  const std::string& first = traj.warnings().front();
  std::fprintf(stderr, " (first: %s)\n", first.c_str());
}

struct FrameJob {
  double time_s;
  facet::Pose pose;
  bool mirror_far_side;
};

// Renders frames [begin, end) of `jobs` into `frames` with `threads` workers, each with its own
// workspace (the avatar is shared read-only). Returns "" or the first failure.
std::string render_batch(const facet::Avatar& avatar, const facet::Trajectory& traj, const facet::Camera& cam,
                         const std::vector<FrameJob>& jobs, size_t begin, size_t end,
                         std::vector<facet::Workspace>& workspaces, std::vector<std::vector<uint8_t>>& frames) {
  const size_t threads = workspaces.size();
  std::vector<std::string> problems(threads);
  auto worker = [&](size_t w) {
    std::vector<float> params(avatar.parameter_count());
    const uint32_t K = avatar.shape_mode_count(), N = avatar.prototype_count();
    for (size_t f = begin + w; f < end; f += threads) {
      if (traj.sample(jobs[f].time_s, params) != facet::Status::kOk) {
        problems[w] = "sampling the trajectory failed at frame " + std::to_string(f);
        return;
      }
      facet::SynthesizeJob job;
      job.avatar = &avatar;
      job.shape = facet::Span<const float>(params.data(), K);
      job.texture = facet::Span<const float>(params.data() + K, N);
      job.pose = jobs[f].pose;
      job.camera = cam;
      job.workspace = workspaces[w].bytes();
      job.pixels = frames[f - begin];
      job.mirror_far_side = jobs[f].mirror_far_side;
      if (job.Run() != facet::Status::kOk) {
        problems[w] = "synthesis failed at frame " + std::to_string(f) + ": " + job.error;
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  size_t started = 1;   // workers [1, started) run on threads of their own
  for (; started < threads; ++started) {
    try {
      pool.emplace_back(worker, started);
    } catch (const std::system_error&) {
      break;   // the system has no thread to spare: this thread renders the rest's frames
    }
  }
  worker(0);
  for (size_t w = started; w < threads; ++w) worker(w);
  for (std::thread& t : pool) t.join();
  for (const std::string& p : problems)
    if (!p.empty()) return p;
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  TalkOptions opt;
  std::string problem;
  if (!facet::samples::parse_talk_options(argc, argv, &opt, &problem)) {
    if (problem == "help") {
      std::fputs(facet::samples::talk_usage(), stdout);
      return 0;
    }
    std::fprintf(stderr, "facet-talk: %s\n%s", problem.c_str(), facet::samples::talk_usage());
    return 64;
  }
  const bool mp4 = facet::samples::wants_mp4(opt.output);
  // Fail before any work when the video cannot be made.
  if (mp4 && facet::samples::find_program("ffmpeg").empty())
    return fail("the ffmpeg program is not on PATH; install it (scripts/setup does: apt-get install ffmpeg) "
                "or give -o a folder name to write PNG frames instead of an mp4");

  facet::Avatar avatar;
  facet::Error err = facet::Avatar::load_file(opt.asset_path, &avatar);
  if (!err.ok()) return fail(load_problem(opt.asset_path, err));

  // Speech: audio and phonemes on one clock.
  const std::string voice = opt.language == "cmn" ? facet::text::kVoiceMandarin : facet::text::kVoiceEnglish;
  facet::text::Speech speech;
  const facet::format::Error serr = facet::text::speak(opt.text, voice, &speech);
  if (!serr.ok()) return fail("espeak-ng could not speak the text: " + serr.to_string());
  if (speech.samples.empty() || speech.phonemes.empty()) return fail("espeak-ng produced no speech for the text");

  facet::Trajectory traj;
  err = facet::plan_trajectory(avatar, speech.phonemes, {}, &traj);
  if (!err.ok()) return fail("planning failed: " + err.message);
  report_unknown_phonemes(traj);

  // Output geometry: the frontal capture camera, resized; mp4 (yuv420p) needs even sizes.
  const facet::Camera capture = avatar.capture_camera(0);
  uint32_t W = opt.width_px ? opt.width_px : capture.width_px;
  uint32_t H = opt.height_px ? opt.height_px : capture.height_px;
  if (mp4) {
    W &= ~1u;
    H &= ~1u;
  }
  const facet::Camera cam = facet::samples::resized_camera(capture, W, H);
  const double fps = avatar.frame_rate_hz();
  const double duration_s = speech.duration_s();
  const size_t frame_count = std::max<size_t>(1, static_cast<size_t>(std::lround(duration_s * fps)));
  std::vector<FrameJob> jobs(frame_count);
  for (size_t f = 0; f < frame_count; ++f) {
    const double t = static_cast<double>(f) / fps;
    const float u = frame_count > 1 ? static_cast<float>(f) / static_cast<float>(frame_count - 1) : 0.0f;
    const float yaw_deg = opt.yaw0_deg + (opt.yaw1_deg - opt.yaw0_deg) * facet::samples::ease_in_out(u);
    jobs[f] = {t, facet::Pose{static_cast<float>(yaw_deg * kPi / 180.0), 0.0f, 0.0f}, opt.mirror_far_side};
  }
  std::printf("facet-talk: \"%s\" (%s): %zu phonemes, %.2f s of speech, %zu frames at %g Hz, %ux%u\n",
              opt.text.c_str(), voice.c_str(), speech.phonemes.size(), duration_s, frame_count, fps, W, H);

  // Audio file for ffmpeg (removed afterwards), or speech.wav inside the PNG folder.
  const std::vector<uint8_t> wav = facet::text::encode_wav(speech.samples, speech.sample_rate_hz);
  std::unique_ptr<facet::samples::FrameSink> sink;
  std::string wav_path;
  if (mp4) {
    if (!facet::samples::make_parent_folders(opt.output, &problem)) return fail(problem);
    wav_path = opt.output + ".speech.wav";
    if (!facet::samples::write_file(wav_path, wav.data(), wav.size(), &problem)) return fail(problem);
    sink = facet::samples::open_mp4_sink(opt.output, W, H, fps, wav_path, &problem);
  } else {
    sink = facet::samples::open_png_folder_sink(opt.output, W, H, &problem);
    if (sink && !facet::samples::write_file(opt.output + "/speech.wav", wav.data(), wav.size(), &problem))
      sink.reset();
  }
  if (!sink) {
    if (!wav_path.empty()) std::remove(wav_path.c_str());
    return fail(problem);
  }

  const size_t threads = opt.threads ? opt.threads
                                     : std::clamp(std::thread::hardware_concurrency(), 1u, facet::samples::kMaxThreads);
  std::vector<facet::Workspace> workspaces;
  for (size_t i = 0; i < threads; ++i) workspaces.emplace_back(avatar);
  const size_t batch = 4 * threads;
  std::vector<std::vector<uint8_t>> frames(batch, std::vector<uint8_t>(size_t{3} * W * H));
  facet::samples::ContactSheet sheet(W, H, static_cast<uint32_t>(frame_count));

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  double render_s = 0;
  bool ok = true;
  for (size_t begin = 0; begin < frame_count && ok; begin += batch) {
    const size_t end = std::min(frame_count, begin + batch);
    const auto r0 = Clock::now();
    problem = render_batch(avatar, traj, cam, jobs, begin, end, workspaces, frames);
    render_s += std::chrono::duration<double>(Clock::now() - r0).count();
    if (!problem.empty()) {
      ok = false;
      break;
    }
    for (size_t f = begin; f < end && ok; ++f) {
      sheet.offer(static_cast<uint32_t>(f), frames[f - begin].data());
      ok = sink->write(frames[f - begin].data(), &problem);
    }
    if (!opt.quiet) {
      const double el = std::chrono::duration<double>(Clock::now() - t0).count();
      std::fprintf(stderr, "\rfacet-talk: frame %zu/%zu  %.1f frames/s", end, frame_count,
                   static_cast<double>(end) / std::max(el, 1e-9));
      std::fflush(stderr);
    }
  }
  if (!opt.quiet) std::fputc('\n', stderr);
  std::string finish_problem;
  const bool finished = sink->finish(&finish_problem);
  if (!wav_path.empty()) std::remove(wav_path.c_str());
  if (!ok) return fail(problem);
  if (!finished) return fail(finish_problem);
  const double total_s = std::chrono::duration<double>(Clock::now() - t0).count();

  std::vector<uint8_t> png;
  const std::string sheet_path = facet::samples::contact_sheet_path(opt.output);
  if (!sheet.encode_png(&png, &problem) || !facet::samples::write_file(sheet_path, png.data(), png.size(), &problem))
    return fail(problem);

  if (!opt.gltf_output.empty()) {
    if (!facet::samples::write_portable_animation(opt.asset_path, avatar, traj, opt.text, opt.gltf_output, &problem))
      return fail(problem);
    std::printf("facet-talk: wrote %s (glTF morph-weight animation, %u keyframes)\n", opt.gltf_output.c_str(),
                traj.frame_count());
  }
  std::printf("facet-talk: wrote %s (%zu frames, %.2f s) and %s\n", opt.output.c_str(), frame_count,
              static_cast<double>(frame_count) / fps, sheet_path.c_str());
  std::printf("facet-talk: synthesis %.1f frames/s on %zu thread(s) (%.1f frames/s including encoding)\n",
              static_cast<double>(frame_count) / std::max(render_s, 1e-9), threads,
              static_cast<double>(frame_count) / std::max(total_s, 1e-9));
  return 0;
}
