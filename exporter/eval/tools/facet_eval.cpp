// facet-eval SUBJECT.glb CORPUS --held-out N --json report.json [--figures DIR]: scores a trained
// subject against the ground truth of a synthetic corpus (issue 7, docs/quality.md).
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <string>
#include <vector>

#include "facet/eval/evaluation.h"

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
               "Exit 0 when scored (1 with --require-targets if a target of issue 7 is missed), 2 on error.\n");
}

bool parse_uint(const char* s, uint32_t* out) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (!end || *end || v < 0 || v > 1000000) return false;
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
  bool require = false, quiet = false, have_held_out = false;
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
    auto number = [&](const char* name, uint32_t* out) {
      const char* v = value(name);
      if (!parse_uint(v, out)) {
        std::fprintf(stderr, "facet-eval: %s: '%s' is not a non-negative integer\n", name, v);
        std::exit(2);
      }
    };
    if (a == "--held-out") {
      number("--held-out", &opt.held_out);
      have_held_out = true;
    } else if (a == "--json") {
      opt.json_path = value("--json");
    } else if (a == "--figures") {
      opt.figures_dir = value("--figures");
    } else if (a == "--markdown") {
      opt.markdown_path = value("--markdown");
    } else if (a == "--markdown-images") {
      opt.markdown_image_dir = value("--markdown-images");
    } else if (a == "--command") {
      opt.command = value("--command");
    } else if (a == "--threads") {
      number("--threads", &opt.threads);
    } else if (a == "--frame-step") {
      number("--frame-step", &opt.frame_step);
    } else if (a == "--strip-frames") {
      number("--strip-frames", &opt.strip_frames);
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
    usage(stderr);
    return 2;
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
