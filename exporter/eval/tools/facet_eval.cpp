// facet-eval SUBJECT.glb CORPUS --held-out N --json report.json [--figures DIR]: scores a trained
// subject against the ground truth of a synthetic corpus (issue 7, docs/quality.md).
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <cstdlib>
#include <cmath>
#include <string>
#include <vector>

#include "facet/eval/evaluation.h"
#include "facet/format/number_text.h"

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: facet-eval SUBJECT.glb CORPUS --held-out N [--json report.json] [--figures DIR]\n"
               "                  [--markdown FILE [--markdown-images DIR] [--command TEXT]]\n"
               "                  [--threads N] [--frame-step K] [--strip-frames N] [--mirror]\n"
               "                  [--planner auto|gaussian|dominance] [--shape-texture on|off]\n"
               "                  [--require-targets] [--quiet]\n"
               "Fits, plans and synthesizes the last N utterances of CORPUS (those facet-export --hold-out N\n"
               "left out) at view 1 and view 2 (the capture views, 0 and 1 in the SDK and the asset) and every\n"
               "novel yaw of truth/, and scores them against the truth.\n"
               "--mirror: a yaw far on the side the capture views never saw is drawn as the mirror image of the\n"
               "captured side (default: as captured).\n"
               "--planner: the trajectory model that plans the planned frames (default auto: the dominance\n"
               "model where the subject has one, as the SDK plans; gaussian: the class Gaussians).\n"
               "--shape-texture: off plans without the subject's texture by shape (default on, as the SDK).\n"
               "--json FILE: every score (report.json); --figures DIR: the side-by-side strips, the close-ups\n"
               "and the trajectory plot as PNGs; --markdown FILE: the docs/quality.md page (its images linked\n"
               "from --markdown-images DIR, default images; --command TEXT quoted as the command that made it).\n"
               "--threads N: worker threads, 1..256 (default 2); --frame-step K: score every K-th frame\n"
               "(default 1; the trajectories use every frame); --strip-frames N: columns of each strip (default 4).\n"
               "Exit 0 when scored (1 with --require-targets if a target of issue 7 is missed), 2 on error.\n");
}

bool parse_uint(const char* s, uint32_t lo, uint32_t hi, uint32_t* out) {
  uint64_t v = 0;
  if (!s || !facet::format::parse_whole_number(s, lo, hi, &v)) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}

std::string cell(double v, const char* fmt) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  facet::eval::EvalOptions opt;
  bool require = false, quiet = false, have_held_out = false, have_markdown_images = false;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "facet-eval: %s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&](const char* name, uint32_t lo, uint32_t hi, uint32_t* out) {
      const char* v = value(name);
      if (!parse_uint(v, lo, hi, out)) {
        std::fprintf(stderr, "facet-eval: %s needs a whole number from %u to %u, got '%s'\n", name, lo, hi, v);
        std::exit(2);
      }
    };
    if (a == "--held-out") {
      number("--held-out", 1, 1000000, &opt.held_out);
      have_held_out = true;
    } else if (a == "--json") {
      opt.json_path = value("--json");
    } else if (a == "--figures") {
      opt.figures_dir = value("--figures");
    } else if (a == "--markdown") {
      opt.markdown_path = value("--markdown");
    } else if (a == "--markdown-images") {
      opt.markdown_image_dir = value("--markdown-images");
      have_markdown_images = true;
    } else if (a == "--command") {
      opt.command = value("--command");
    } else if (a == "--threads") {
      number("--threads", 1, 256, &opt.threads);
    } else if (a == "--frame-step") {
      number("--frame-step", 1, 1000000, &opt.frame_step);
    } else if (a == "--strip-frames") {
      number("--strip-frames", 1, 1000, &opt.strip_frames);
    } else if (a == "--mirror") {
      opt.mirror_far_side = true;
    } else if (a == "--planner") {
      const std::string v = value("--planner");
      if (v == "auto") opt.planner = facet::Planner::kAuto;
      else if (v == "gaussian") opt.planner = facet::Planner::kGaussian;
      else if (v == "dominance") opt.planner = facet::Planner::kDominance;
      else {
        std::fprintf(stderr, "facet-eval: --planner needs auto, gaussian or dominance\n");
        return 2;
      }
    } else if (a == "--shape-texture") {
      const std::string v = value("--shape-texture");
      if (v == "on") opt.shape_texture = true;
      else if (v == "off") opt.shape_texture = false;
      else {
        std::fprintf(stderr, "facet-eval: --shape-texture needs on or off\n");
        return 2;
      }
    } else if (a == "--require-targets") {
      require = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "facet-eval: unknown option %s\n", a.c_str());
      usage(stderr);
      return 2;
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2 || !have_held_out) {
    if (positional.size() > 2) std::fprintf(stderr, "facet-eval: unexpected argument '%s'\n", positional[2].c_str());
    else if (positional.size() < 2) std::fprintf(stderr, "facet-eval: needs SUBJECT.glb and CORPUS\n");
    else std::fprintf(stderr, "facet-eval: needs --held-out N (the utterances facet-export --hold-out N left out)\n");
    usage(stderr);
    return 2;
  }
  if (have_markdown_images && opt.markdown_path.empty()) {
    std::fprintf(stderr, "facet-eval: --markdown-images needs --markdown\n");
    return 2;
  }
  // Where the results go, before the run (it takes seconds to minutes).
  for (const std::string* out : {&opt.json_path, &opt.markdown_path}) {
    if (out->empty()) continue;
    const std::filesystem::path p(*out);
    std::error_code ec;
    const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
    if (std::filesystem::is_directory(p, ec) || !std::filesystem::is_directory(dir, ec)) {
      std::fprintf(stderr, "facet-eval: cannot write %s: %s\n", out->c_str(),
                   std::filesystem::is_directory(p, ec) ? "it is a folder" : "its folder does not exist");
      return 2;
    }
  }
  opt.subject_path = positional[0];
  opt.corpus_dir = positional[1];
  if (!quiet) opt.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  facet::eval::EvalReport rep;
  std::string err;
  if (!facet::eval::run_evaluation(opt, &rep, &err)) {
    std::fprintf(stderr, "facet-eval: %s\n", err.c_str());
    return 2;
  }
  std::printf("held-out utterances %zu, frames %u (scored %u); fit landmark RMS median %.3f px, texture RMS median %.2f\n",
              rep.held_out_ids.size(), rep.frames, rep.scored_frames, rep.fit_landmark_rms_median_px,
              rep.fit_texture_rms_median);
  std::printf("%-7s %-16s %10s %10s %10s %10s %10s\n", "view", "variant", "mouth dB", "mouth SSIM", "face dB",
              "face SSIM", "lm err px");
  for (const auto& t : rep.targets)
    for (int k = 0; k < facet::eval::kVariantCount; ++k) {
      const auto& s = t.variants[k];
      std::printf("%-7s %-16s %10s %10s %10s %10s %10s\n", t.name.c_str(),
                  facet::eval::variant_name(static_cast<facet::eval::Variant>(k)),
                  cell(s.mouth_psnr_db, "%.2f").c_str(), cell(s.mouth_ssim, "%.4f").c_str(),
                  cell(s.face_psnr_db, "%.2f").c_str(), cell(s.face_ssim, "%.4f").c_str(),
                  cell(s.landmark_error_px, "%.2f").c_str());
    }
  std::printf("trajectory RMSE (normalized): planned %.4f, step baseline %.4f, linear baseline %.4f\n",
              rep.trajectory[1].rmse, rep.trajectory[2].rmse, rep.trajectory[3].rmse);
  for (const auto& c : rep.checks)
    std::printf("[%s] %s: %s\n", c.met ? "met" : "MISSED", c.name.c_str(), cell(c.value, "%.4f").c_str());
  for (const auto& w : rep.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return require && !rep.all_met() ? 1 : 0;
}
