// facet-export — trains a talking-head subject from a corpus and writes it as a Facet asset.
//
//   facet-export CORPUS -o SUBJECT.glb [--report DIR] [--prototypes N] [--modes N|auto]
//                [--hull-prototypes N] [--prototype-rounds N] [--texel-cache-mb N] [--hold-out N]
//                [--sample-means] [--dominance auto|on|off] [--shape-texture auto|off] [--draco]
//                [--head-shell] [--threads N] [--quiet]
//   facet-export calibrate --pattern COLSxROWS --square-mm S --view1 GLOB --view2 GLOB
//                -o calibration.yml
//
// The export runs the steps of facet::exporter::run_export (docs/exporter.md) and prints one
// progress line per event on stderr, each with the time since the start. The asset is written
// atomically (temporary file, then rename): an export that fails or is killed leaves whatever was
// at SUBJECT.glb before untouched.
//
// Exit status: 0 success, 1 the export or calibration failed (message on stderr names the step and
// frame), 2 the corpus fails the corpus check or cannot be read, 64 bad usage.
#include <glob.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "facet/exporter/calibration.h"
#include "facet/exporter/pipeline.h"

namespace fe = facet::exporter;

namespace {

constexpr int kExitFailed = 1;
constexpr int kExitCorpus = 2;
constexpr int kExitUsage = 64;

const char* const kUsage =
    "usage: facet-export CORPUS -o SUBJECT.glb [--report DIR] [--prototypes N] [--hull-prototypes N]\n"
    "                    [--prototype-rounds N] [--texel-cache-mb N] [--modes N|auto]\n"
    "                    [--hold-out N] [--sample-means] [--dominance auto|on|off] [--shape-texture auto|off]\n"
    "                    [--draco] [--head-shell]\n"
    "                    [--threads N] [--quiet]\n"
    "       facet-export calibrate --pattern COLSxROWS --square-mm S --view1 GLOB --view2 GLOB\n"
    "                    -o calibration.yml\n"
    "\n"
    "export options:\n"
    "  -o, --output PATH    the asset to write (.glb), replaced atomically at the end\n"
    "  --report DIR         write DIR/report.json and PNG figures\n"
    "  --prototypes N       prototypes per view, the reference frame included (default 32)\n"
    "  --hull-prototypes N  of the prototypes, how many are chosen one by one as the frame the others\n"
    "                       blend worst, the rest by k-means (default 8; 0: all by k-means, as the paper)\n"
    "  --prototype-rounds N at most N rounds of refining the prototype images (all but the reference)\n"
    "                       for the blends, alternated with fitting the frames' texture weights;\n"
    "                       stops when a round gains < 1 % (default 8; 0: the recorded frames)\n"
    "  --texel-cache-mb N   memory for the refinement's copy of the frames' layout texels (about\n"
    "                       91 KB a frame pair); past it the frames are decoded again each round,\n"
    "                       with the same result (default 1024)\n"
    "  --modes N|auto       PDM shape modes, or auto: as many as keep 95 % of the variance (default)\n"
    "  --hold-out N         leave the last N utterances out of training to measure the trajectory\n"
    "                       model on them (default 0)\n"
    "  --sample-means       keep the phoneme classes' sample means instead of refining them for the\n"
    "                       trajectory planner\n"
    "  --dominance MODE     the dominance trajectory model: auto fits it and keeps it when it plans\n"
    "                       the validation utterances better than the Gaussians (default), on keeps\n"
    "                       it whatever the validation says, off leaves it out\n"
    "  --shape-texture MODE the texture by shape: auto builds it and keeps it when it plans the\n"
    "                       validation utterances' texture better (default), off leaves it out\n"
    "  --draco              Draco-compress the rigid head primitive\n"
    "  --head-shell         with clean plates of both views: the rigid part reaches out to the\n"
    "                       subject's outline (hair, ears, neck) and the background leaves out what\n"
    "                       the head draws, so a turned head does not show its captured image twice\n"
    "  --threads N          worker threads (default: the number of cores)\n"
    "  --quiet              no progress lines\n"
    "calibrate options:\n"
    "  --pattern COLSxROWS  inner corners of the chessboard per row and per column (e.g. 9x6)\n"
    "  --square-mm S        side of one square in millimetres\n"
    "  --view1 GLOB         frontal camera images (quote the pattern), sorted by name\n"
    "  --view2 GLOB         half-profile camera images, paired with --view1 by sorted order\n"
    "  -o PATH              the calibration.yml to write\n"
    "exit status: 0 done, 1 failed, 2 corpus refused or unreadable, 64 bad usage\n";

using Clock = std::chrono::steady_clock;

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "facet-export: %s\n%s", msg.c_str(), kUsage);
  return kExitUsage;
}

// Parses a whole decimal integer in [lo, hi].
bool parse_int(const char* s, long lo, long hi, long* out) {
  if (!s || !*s) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || *end != '\0' || v < lo || v > hi) return false;
  *out = v;
  return true;
}

bool parse_double(const char* s, double* out) {
  if (!s || !*s) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (errno != 0 || *end != '\0' || !(v == v)) return false;
  *out = v;
  return true;
}

// Files matching a shell pattern, sorted by name (glob(3) sorts).
std::vector<std::string> expand_glob(const std::string& pattern) {
  std::vector<std::string> files;
  glob_t g{};
  if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) files.emplace_back(g.gl_pathv[i]);
  ::globfree(&g);
  return files;
}

// Writes the calibration next to `path` and renames it into place, so a failed run leaves an
// older calibration.yml intact.
fe::Status write_calibration_atomically(const std::string& path, const fe::StereoRig& rig) {
  // The suffix keeps FileStorage's YAML format (it picks the format from the extension).
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + ".yml";
  fe::Status st = fe::write_calibration_yml(tmp, rig);
  if (!st.ok()) {
    std::remove(tmp.c_str());
    return st;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    return fe::Status::error("calibration", "cannot rename " + tmp + " to " + path + ": " + why);
  }
  return st;
}

int run_calibrate(int argc, char** argv) {
  std::string pattern_text, view1_glob, view2_glob, out_path;
  double square_mm = 0;
  bool have_square = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    } else if (a == "--pattern") {
      if (!(v = value())) return usage_error("--pattern needs COLSxROWS");
      pattern_text = v;
    } else if (a == "--square-mm") {
      if (!(v = value()) || !parse_double(v, &square_mm) || !(square_mm > 0))
        return usage_error("--square-mm needs a positive number of millimetres");
      have_square = true;
    } else if (a == "--view1") {
      if (!(v = value())) return usage_error("--view1 needs a file pattern");
      view1_glob = v;
    } else if (a == "--view2") {
      if (!(v = value())) return usage_error("--view2 needs a file pattern");
      view2_glob = v;
    } else if (a == "-o" || a == "--output") {
      if (!(v = value())) return usage_error("-o needs a path");
      out_path = v;
    } else {
      return usage_error("calibrate: unexpected argument '" + a + "'");
    }
  }
  if (pattern_text.empty() || !have_square || view1_glob.empty() || view2_glob.empty() || out_path.empty())
    return usage_error("calibrate needs --pattern, --square-mm, --view1, --view2 and -o");
  fe::ChessboardPattern pattern;
  {
    const size_t x = pattern_text.find_first_of("xX");
    long cols = 0, rows = 0;
    if (x == std::string::npos || !parse_int(pattern_text.substr(0, x).c_str(), 2, 100, &cols) ||
        !parse_int(pattern_text.substr(x + 1).c_str(), 2, 100, &rows))
      return usage_error("--pattern '" + pattern_text + "': expected COLSxROWS inner corners, e.g. 9x6");
    pattern.inner_cols = static_cast<int>(cols);
    pattern.inner_rows = static_cast<int>(rows);
    pattern.square_m = square_mm / 1000.0;
  }
  const std::vector<std::string> f1 = expand_glob(view1_glob), f2 = expand_glob(view2_glob);
  if (f1.empty()) {
    std::fprintf(stderr, "facet-export calibrate: no file matches --view1 '%s'\n", view1_glob.c_str());
    return kExitFailed;
  }
  if (f2.empty()) {
    std::fprintf(stderr, "facet-export calibrate: no file matches --view2 '%s'\n", view2_glob.c_str());
    return kExitFailed;
  }
  if (f1.size() != f2.size()) {
    std::fprintf(stderr,
                 "facet-export calibrate: --view1 matches %zu files but --view2 matches %zu; the pairs are "
                 "matched by sorted name, so both views need the same number of images\n",
                 f1.size(), f2.size());
    return kExitFailed;
  }
  std::vector<cv::Mat> v1, v2;
  for (size_t i = 0; i < f1.size(); ++i) {
    for (int v = 0; v < 2; ++v) {
      const std::string& path = v == 0 ? f1[i] : f2[i];
      cv::Mat img;
      try {
        img = cv::imread(path, cv::IMREAD_GRAYSCALE);
      } catch (const cv::Exception& e) {
        std::fprintf(stderr, "facet-export calibrate: %s: %s\n", path.c_str(), e.what());
        return kExitFailed;
      }
      if (img.empty()) {
        std::fprintf(stderr, "facet-export calibrate: %s: not a readable image\n", path.c_str());
        return kExitFailed;
      }
      (v == 0 ? v1 : v2).push_back(img);
    }
  }
  std::fprintf(stderr, "facet-export calibrate: %zu image pairs, pattern %dx%d inner corners, %.3f mm squares\n",
               f1.size(), pattern.inner_cols, pattern.inner_rows, square_mm);
  fe::StereoRig rig;
  const fe::Status st = fe::calibrate_stereo(v1, v2, pattern, &rig);
  if (!st.ok()) {
    std::fprintf(stderr, "facet-export calibrate: %s\n", st.to_string().c_str());
    return kExitFailed;
  }
  const fe::Status ws = write_calibration_atomically(out_path, rig);
  if (!ws.ok()) {
    std::fprintf(stderr, "facet-export calibrate: %s\n", ws.to_string().c_str());
    return kExitFailed;
  }
  const double angle_deg = std::acos(std::max(-1.0, std::min(1.0, (cv::trace(rig.R) - 1) / 2))) * 180.0 / CV_PI;
  std::printf("calibration: %d of %zu pairs used, stereo RMS %.3f px\n", rig.pair_count, f1.size(), rig.rms_px);
  for (int v = 0; v < 2; ++v) {
    const fe::Intrinsics& in = rig.views[static_cast<size_t>(v)];
    std::printf("  view %d: %dx%d, fx %.2f fy %.2f cx %.2f cy %.2f px, k1 %.4f k2 %.4f\n", v + 1, in.width_px,
                in.height_px, in.fx_px, in.fy_px, in.cx_px, in.cy_px, in.distortion[0], in.distortion[1]);
  }
  std::printf("  view 2 from view 1: rotation %.2f deg, baseline %.1f mm\n", angle_deg, 1000.0 * cv::norm(rig.T));
  std::printf("wrote %s\n", out_path.c_str());
  return 0;
}

int run_export_command(int argc, char** argv) {
  fe::ExportOptions opt;
  const unsigned hw = std::thread::hardware_concurrency();
  opt.threads = hw > 0 ? static_cast<int>(hw) : 2;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    long n = 0;
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    } else if (a == "-o" || a == "--output") {
      if (!v) return usage_error(a + " needs a path");
      opt.output_path = v;
      ++i;
    } else if (a == "--report") {
      if (!v) return usage_error("--report needs a directory");
      opt.report_dir = v;
      ++i;
    } else if (a == "--prototypes") {
      if (!parse_int(v, 2, 1024, &n)) return usage_error("--prototypes needs a whole number from 2 to 1024");
      opt.prototypes = static_cast<int>(n);
      ++i;
    } else if (a == "--hull-prototypes") {
      if (!parse_int(v, 0, 1023, &n)) return usage_error("--hull-prototypes needs a whole number from 0 to 1023");
      opt.hull_prototypes = static_cast<int>(n);
      ++i;
    } else if (a == "--prototype-rounds") {
      if (!parse_int(v, 0, 100, &n)) return usage_error("--prototype-rounds needs a whole number from 0 to 100");
      opt.prototype_rounds = static_cast<int>(n);
      ++i;
    } else if (a == "--texel-cache-mb") {
      if (!parse_int(v, 0, 1 << 30, &n)) return usage_error("--texel-cache-mb needs a whole number >= 0");
      opt.texel_cache_mb = static_cast<double>(n);
      ++i;
    } else if (a == "--modes") {
      if (v && std::strcmp(v, "auto") == 0) opt.modes = 0;
      else if (parse_int(v, 1, 256, &n)) opt.modes = static_cast<int>(n);
      else return usage_error("--modes needs 'auto' or a whole number from 1 to 256");
      ++i;
    } else if (a == "--hold-out") {
      if (!parse_int(v, 0, 1000000, &n)) return usage_error("--hold-out needs a whole number >= 0");
      opt.hold_out = static_cast<int>(n);
      ++i;
    } else if (a == "--threads") {
      if (!parse_int(v, 1, 256, &n)) return usage_error("--threads needs a whole number from 1 to 256");
      opt.threads = static_cast<int>(n);
      ++i;
    } else if (a == "--sample-means") {
      opt.refine_means = false;
    } else if (a == "--dominance") {
      const std::string m = v ? v : "";
      if (m == "auto") opt.dominance = facet::exporter::ExportOptions::Dominance::kAuto;
      else if (m == "on") opt.dominance = facet::exporter::ExportOptions::Dominance::kOn;
      else if (m == "off") opt.dominance = facet::exporter::ExportOptions::Dominance::kOff;
      else return usage_error("--dominance needs auto, on or off");
      ++i;
    } else if (a == "--shape-texture") {
      const std::string m = v ? v : "";
      if (m == "auto") opt.shape_texture = facet::exporter::ExportOptions::ShapeTexture::kAuto;
      else if (m == "off") opt.shape_texture = facet::exporter::ExportOptions::ShapeTexture::kOff;
      else return usage_error("--shape-texture needs auto or off");
      ++i;
    } else if (a == "--draco") {
      opt.draco = true;
    } else if (a == "--head-shell") {
      opt.head_shell = true;
    } else if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option '" + a + "'");
    } else if (opt.corpus_dir.empty()) {
      opt.corpus_dir = a;
    } else {
      return usage_error("unexpected argument '" + a + "' (the corpus is '" + opt.corpus_dir + "')");
    }
  }
  if (opt.corpus_dir.empty()) return usage_error("no corpus directory given");
  if (opt.output_path.empty()) return usage_error("no output given (-o SUBJECT.glb)");
  const auto t0 = Clock::now();
  if (!quiet)
    opt.progress = [t0](const std::string& line) {
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      // Multi-line events keep the time column on their first line only.
      std::fprintf(stderr, "facet-export %7.1f s  %s\n", s, line.c_str());
      std::fflush(stderr);
    };
  fe::ExportReport report;
  const fe::Status st = fe::run_export(opt, &report);
  if (!st.ok()) {
    std::fprintf(stderr, "facet-export: %s\n", st.to_string().c_str());
    if (report.asset_written)
      std::fprintf(stderr, "facet-export: %s was written; the step that failed came after it\n", opt.output_path.c_str());
    else if (!report.times.empty())
      std::fprintf(stderr, "facet-export: nothing was written to %s\n", opt.output_path.c_str());
    return st.step == "corpus" ? kExitCorpus : kExitFailed;
  }
  std::printf("facet-export: wrote %s in %.1f s (peak memory %.0f MB)\n", opt.output_path.c_str(),
              report.total_seconds, report.peak_rss_kb / 1024.0);
  std::printf("  steps:");
  for (const fe::StepTime& t : report.times) std::printf(" %s %.1f s;", t.step.c_str(), t.seconds);
  std::printf("\n  %u frame pairs, %d texture components, %d prototypes, %d shape modes, calibration RMS %.3f px\n",
              report.frame_count, report.texture_components, static_cast<int>(report.prototype_frames.size()),
              report.pdm_modes, report.calibration_rms_px);
  if (report.landmark3d_points > 0)
    std::printf("  3-D landmarks vs truth: median %.3f mm, p90 %.3f mm over %d points\n", report.landmark3d_median_mm,
                report.landmark3d_p90_mm, report.landmark3d_points);
  for (const std::string& w : report.warnings) std::fprintf(stderr, "facet-export: warning: %s\n", w.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "calibrate") == 0) return run_calibrate(argc, argv);
  if (argc < 2) return usage_error("no corpus directory given");
  return run_export_command(argc, argv);
}
