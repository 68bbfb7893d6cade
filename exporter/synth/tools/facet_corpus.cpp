// facet-corpus: check a corpus, or synthesize the built-in talking subject (docs/corpus-format.md).
//
//   facet-corpus check DIR [--quick] [--max-problems N] [--progress]
//       every problem as "file:line: message" on stdout; exit 0 clean, 1 problems, 2 unreadable
//   facet-corpus synth --out DIR [--seed N] [--sentences N] [--language en|cmn] [--size WxH]
//                      [--fps F] [--noise PX] [--threads N] [--novel N] [--novel-yaws Y,Y,...]
//                      [--boards N] [--format jpg|png] [--progress]
//       exit 0 written, 2 bad arguments or failure
//   facet-corpus sheet DIR --out SHEET.png [--frames F,F,...|--count N] [--shrink S] [--landmarks]
//       a contact sheet of both views (default: the frames with the widest-open mouth)
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "facet/exporter/corpus.h"
#include "facet/exporter/synth.h"

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: facet-corpus check DIR [--quick] [--max-problems N] [--progress]\n"
               "       facet-corpus synth --out DIR [--seed N] [--sentences N] [--language en|cmn]\n"
               "                          [--size WxH] [--fps F] [--noise PX] [--threads N]\n"
               "                          [--novel N] [--novel-yaws Y,Y,...] [--boards N] [--format jpg|png]\n"
               "                          [--progress]\n"
               "       facet-corpus sheet DIR --out SHEET.png [--frames F,F,...|--count N] [--shrink S]\n"
               "                          [--landmarks]\n"
               "check: reads every file of the corpus and prints each problem as file:line: message;\n"
               "       exit 0 clean, 1 problems found, 2 unreadable (no usable manifest or utterance list) or a\n"
               "       bad command line.\n"
               "       --quick reads PNG headers instead of decoding every frame.\n"
               "synth: writes the synthetic talking subject (two views, landmarks, alignments, audio,\n"
               "       calibration, chessboards, truth/) into DIR; defaults: seed 1, 40 sentences, en,\n"
               "       640x480, 25 fps, noise 0.7 px, 2 threads, 3 novel-view utterances rendered at\n"
               "       camera yaws 15, 30 and 60 degrees (--novel-yaws: whole degrees in (-90, 90); the\n"
               "       half-profile camera is at 45, negative yaws look at the side it does not see),\n"
               "       10 boards, JPEG frames (quality 95; --format png for lossless frames).\n"
               "sheet: a contact sheet PNG of both views (default: the 4 widest-open mouths).\n");
}

// "15,30,-30": comma-separated degrees (the synthesizer checks their range).
bool parse_yaws(const char* s, std::vector<double>* out) {
  out->clear();
  const char* p = s;
  while (*p) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(p, &end);
    if (end == p || errno == ERANGE || !std::isfinite(v)) return false;
    out->push_back(v);
    if (*end == ',') ++end;
    else if (*end) return false;
    p = end;
  }
  return !out->empty();
}

bool parse_u64(const char* s, uint64_t* out) {
  if (!s || !*s || *s == '-') return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (*end || errno == ERANGE) return false;
  *out = v;
  return true;
}
bool parse_u32(const char* s, uint32_t* out) {
  uint64_t v = 0;
  if (!parse_u64(s, &v) || v > 0xffffffffull) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}
bool parse_double(const char* s, double* out) {
  if (!s || !*s) return false;
  char* end = nullptr;
  errno = 0;
  *out = std::strtod(s, &end);
  return !*end && errno != ERANGE;
}

// On a terminal one line rewritten in place; in a log (stderr not a terminal) a line per tenth.
void check_progress(uint32_t done, uint32_t total, void*) {
  static const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (tty) {
    std::fprintf(stderr, "\rcheck: %u/%u frames", done, total);
    if (done == total) std::fprintf(stderr, "\n");
  } else {
    static uint32_t last = UINT32_MAX;   // the checker reports the last count twice when it is a multiple of 64
    if (done == last) return;
    last = done;
    const uint32_t tenth = std::max(1u, total / 10);
    if (done / tenth == (done - std::min(done, 64u)) / tenth && done != total) return;   // no tenth crossed
    std::fprintf(stderr, "check: %u/%u frames\n", done, total);
  }
  std::fflush(stderr);
}

int run_check(int argc, char** argv) {
  std::string dir;
  facet::exporter::CheckOptions options;
  bool progress = false;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      options.decode_images = false;
    } else if (a == "--progress") {
      progress = true;
    } else if (a == "--max-problems" && i + 1 < argc) {
      if (!parse_u32(argv[++i], &options.max_problems) || options.max_problems == 0) {
        std::fprintf(stderr, "facet-corpus check: --max-problems needs a positive integer\n");
        return 2;
      }
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "facet-corpus check: unknown option '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    } else if (dir.empty()) {
      dir = a;
    } else {
      std::fprintf(stderr, "facet-corpus check: more than one directory given\n");
      return 2;
    }
  }
  if (dir.empty()) {
    usage(stderr);
    return 2;
  }
  std::vector<facet::exporter::CorpusProblem> problems;
  const int rc = facet::exporter::check_corpus(dir, options, &problems, progress ? check_progress : nullptr, nullptr);
  for (const auto& p : problems) std::printf("%s\n", p.to_string().c_str());
  if (rc == 0) std::fprintf(stderr, "%s: corpus is valid\n", dir.c_str());
  else if (rc == 1) std::fprintf(stderr, "%s: %zu problem(s)\n", dir.c_str(), problems.size());
  else std::fprintf(stderr, "%s: corpus is unreadable\n", dir.c_str());
  return rc;
}

int run_synth(int argc, char** argv) {
  facet::exporter::SynthOptions o;
  auto need = [&](int i) {
    if (i + 1 >= argc) {
      std::fprintf(stderr, "facet-corpus synth: %s needs a value\n", argv[i]);
      return false;
    }
    return true;
  };
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    bool ok = true;
    if (a == "--progress") {
      o.progress = true;
      continue;
    }
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    }
    if (!need(i)) return 2;
    const char* v = argv[++i];
    if (a == "--out") o.out_dir = v;
    else if (a == "--seed") ok = parse_u64(v, &o.seed);
    else if (a == "--sentences") ok = parse_u32(v, &o.sentences);
    else if (a == "--language") o.language = v;
    else if (a == "--format") o.image_format = v;
    else if (a == "--threads") ok = parse_u32(v, &o.threads);
    else if (a == "--novel") ok = parse_u32(v, &o.novel_view_utterances);
    else if (a == "--novel-yaws") ok = parse_yaws(v, &o.novel_yaws_deg);
    else if (a == "--boards") ok = parse_u32(v, &o.chessboard_poses);
    else if (a == "--fps") ok = parse_double(v, &o.frame_rate_hz);
    else if (a == "--noise") ok = parse_double(v, &o.landmark_noise_px);
    else if (a == "--size") {
      unsigned w = 0, h = 0;
      char tail = 0;
      ok = std::sscanf(v, "%ux%u%c", &w, &h, &tail) == 2;
      o.width_px = w;
      o.height_px = h;
    } else {
      std::fprintf(stderr, "facet-corpus synth: unknown option '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
    if (!ok) {
      std::fprintf(stderr, "facet-corpus synth: bad value '%s' for %s\n", v, a.c_str());
      return 2;
    }
  }
  if (o.out_dir.empty()) {
    std::fprintf(stderr, "facet-corpus synth: --out DIR is required\n");
    usage(stderr);
    return 2;
  }
  if (o.novel_view_utterances > o.sentences) o.novel_view_utterances = o.sentences;
  facet::exporter::SynthReport report;
  const facet::format::Error e = facet::exporter::synthesize_corpus(o, &report);
  if (!e.ok()) {
    std::fprintf(stderr, "facet-corpus synth: %s\n", e.to_string().c_str());
    return 2;
  }
  std::fprintf(stderr, "%s: %u utterances, %.1f s of speech, %u frames per view, written in %.1f s\n",
               o.out_dir.c_str(), report.utterances, report.speech_s, report.frames, report.elapsed_s);
  return 0;
}

}  // namespace

// A contact sheet: the chosen frames of both views side by side (row 0 view 0, row 1 view 1),
// downscaled by `shrink`, optionally with the landmarks (green visible, red hidden).
int run_sheet(int argc, char** argv) {
  std::string dir, out;
  std::vector<uint32_t> frames;
  uint32_t count = 4, shrink = 2;
  bool marks = false;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--landmarks") {
      marks = true;
    } else if ((a == "--out" || a == "--frames" || a == "--count" || a == "--shrink") && i + 1 < argc) {
      const char* v = argv[++i];
      bool ok = true;
      if (a == "--out") out = v;
      else if (a == "--count") ok = parse_u32(v, &count) && count > 0 && count <= 32;
      else if (a == "--shrink") ok = parse_u32(v, &shrink) && shrink >= 1 && shrink <= 8;
      else {
        std::string list = v;
        size_t pos = 0;
        while (ok && pos <= list.size()) {
          size_t comma = list.find(',', pos);
          if (comma == std::string::npos) comma = list.size();
          uint32_t f = 0;
          ok = parse_u32(list.substr(pos, comma - pos).c_str(), &f);
          frames.push_back(f);
          pos = comma + 1;
        }
      }
      if (!ok) {
        std::fprintf(stderr, "facet-corpus sheet: bad value '%s' for %s\n", v, a.c_str());
        return 2;
      }
    } else if (dir.empty() && !a.empty() && a[0] != '-') {
      dir = a;
    } else {
      std::fprintf(stderr, "facet-corpus sheet: unexpected argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (dir.empty() || out.empty()) {
    std::fprintf(stderr, "usage: facet-corpus sheet DIR --out SHEET.png [--frames F,F,...|--count N] [--shrink S] [--landmarks]\n");
    return 2;
  }
  facet::exporter::Corpus corpus;
  facet::format::Error e = facet::exporter::Corpus::open(dir, &corpus);
  if (!e.ok()) {
    std::fprintf(stderr, "facet-corpus sheet: %s\n", e.to_string().c_str());
    return 2;
  }
  if (frames.empty()) {
    // The widest-open mouths (from truth/ when present), at least a second apart; else evenly spaced.
    std::vector<facet::exporter::TruthFrame> truth;
    if (corpus.has_truth() && corpus.load_truth_frames(&truth).ok() && !truth.empty()) {
      std::vector<uint32_t> order(truth.size());
      for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return truth[a].articulation.jaw_open > truth[b].articulation.jaw_open;
      });
      const uint32_t gap = static_cast<uint32_t>(corpus.manifest().frame_rate_hz);
      for (uint32_t f : order) {
        if (frames.size() == count) break;
        bool far = true;
        for (uint32_t g : frames) far = far && (f > g ? f - g : g - f) >= gap;
        if (far) frames.push_back(f);
      }
      std::sort(frames.begin(), frames.end());
    } else {
      for (uint32_t k = 0; k < count && corpus.frame_count() > 0; ++k)
        frames.push_back(static_cast<uint32_t>((static_cast<uint64_t>(corpus.frame_count()) * (2 * k + 1)) / (2 * count)));
    }
  }
  std::vector<cv::Mat> rows;
  for (uint32_t v = 0; v < 2; ++v) {
    std::vector<cv::Mat> tiles;
    for (uint32_t f : frames) {
      cv::Mat img;
      e = corpus.load_image(f, v, &img);
      if (!e.ok()) {
        std::fprintf(stderr, "facet-corpus sheet: %s\n", e.to_string().c_str());
        return 2;
      }
      if (marks && corpus.has_landmarks(f, v)) {
        facet::exporter::FrameLandmarks lm;
        if (corpus.load_landmarks(f, v, &lm).ok())
          for (const auto& p : lm.points) {
            const int x = static_cast<int>(p.x_px), y = static_cast<int>(p.y_px);
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx)
                if (x + dx >= 0 && y + dy >= 0 && x + dx < img.cols && y + dy < img.rows)
                  img.at<cv::Vec3b>(y + dy, x + dx) = p.visible ? cv::Vec3b(40, 230, 40) : cv::Vec3b(40, 40, 230);
          }
      }
      // Box-filter downscale by `shrink`.
      cv::Mat small(img.rows / static_cast<int>(shrink), img.cols / static_cast<int>(shrink), CV_8UC3);
      const int s = static_cast<int>(shrink);
      for (int y = 0; y < small.rows; ++y)
        for (int x = 0; x < small.cols; ++x)
          for (int c = 0; c < 3; ++c) {
            int sum = 0;
            for (int dy = 0; dy < s; ++dy)
              for (int dx = 0; dx < s; ++dx) sum += img.at<cv::Vec3b>(y * s + dy, x * s + dx)[c];
            small.at<cv::Vec3b>(y, x)[c] = static_cast<uint8_t>((sum + s * s / 2) / (s * s));
          }
      tiles.push_back(small);
    }
    cv::Mat row;
    cv::hconcat(tiles, row);
    rows.push_back(row);
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  bool ok = false;
  try {
    ok = cv::imwrite(out, sheet, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) {
    std::fprintf(stderr, "facet-corpus sheet: cannot write %s\n", out.c_str());
    return 2;
  }
  std::fprintf(stderr, "%s: frames", out.c_str());
  for (uint32_t f : frames) std::fprintf(stderr, " %u", f);
  std::fprintf(stderr, " of both views\n");
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "check") return run_check(argc - 2, argv + 2);
  if (cmd == "synth") return run_synth(argc - 2, argv + 2);
  if (cmd == "sheet") return run_sheet(argc - 2, argv + 2);
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  std::fprintf(stderr, "facet-corpus: unknown command '%s'\n", cmd.c_str());
  usage(stderr);
  return 2;
}
