// End to end: the small synthetic corpus of the e2e fixture -> facet-export -> facet-validate ->
// the SDK loads the asset; the report holds the figures issue 4 asks for.
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "facet/avatar.hpp"
#include "sdk_test_support.h"
#include "tool_runner.h"

using facet::testing_support::line_with;
using facet::testing_support::run_tool;
using facet::testing_support::ToolRun;

namespace {

bool exists(const std::string& path) {
  struct stat st{};
  return ::stat(path.c_str(), &st) == 0;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kCorpus = std::string(FACET_E2E_DIR) + "/corpus";

}  // namespace

TEST(ExportEndToEnd, SmallCorpusExportsValidatesAndLoads) {
#ifndef FACET_E2E_HAVE_CORPUS
  GTEST_SKIP() << "facet-corpus is not built, so there is no synthetic corpus";
#endif
  ASSERT_TRUE(exists(kCorpus + "/manifest.json")) << "the e2e.synth_small_corpus fixture did not run";
  const std::string out = std::string(FACET_E2E_DIR) + "/export";
  ::mkdir(out.c_str(), 0755);
  const std::string glb = out + "/subject.glb", report = out + "/report";
  std::remove(glb.c_str());
  const ToolRun run = run_tool({FACET_EXPORT_BIN, kCorpus, "-o", glb, "--report", report, "--hold-out", "1",
                                "--threads", "2"},
                               600);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::printf("facet-export took %.1f s\n%s", run.seconds, run.out.c_str());
  // Progress on stderr, one line per step with its time.
  for (const char* step : {"[corpus]", "[calibration]", "[texture_space]", "[pdm]", "[fitting]", "[trajectory]",
                           "[packing]"})
    EXPECT_NE(line_with(run.err, std::string(step) + " "), "") << step << " missing from\n" << run.err;
  EXPECT_NE(run.err.find("peak memory"), std::string::npos);

  const ToolRun val = run_tool({FACET_VALIDATE_BIN, glb}, 60);
  EXPECT_EQ(val.exit_code, 0) << val.out << val.err;
  EXPECT_NE(val.out.find("VALID"), std::string::npos) << val.out;

  facet::Avatar avatar;
  const facet::Error err = facet::Avatar::load_file(glb, &avatar);
  ASSERT_TRUE(err.ok()) << err.message;
  EXPECT_EQ(avatar.prototype_count(), 32u);
  EXPECT_GE(avatar.shape_mode_count(), 2u);
  EXPECT_GT(avatar.phoneme_class_count(), 5u);
  EXPECT_GT(avatar.vertex_count(), 20u);
  EXPECT_GT(avatar.rigid_vertex_count(), 0u);
  EXPECT_FLOAT_EQ(avatar.frame_rate_hz(), 25.0f);

  // report.json with the figures, and the PNG figures.
  const nlohmann::json j = nlohmann::json::parse(read_text(report + "/report.json"), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << "report.json does not parse";
  ASSERT_TRUE(j.contains("calibration"));
  const double rms = j["calibration"]["rms_px"].get<double>();
  EXPECT_GT(rms, 0.0);
  EXPECT_LT(rms, 0.5);
  const double lm_mm = j["truth"]["landmark3d_median_mm"].get<double>();
  std::printf("calibration RMS %.3f px, 3-D landmark median error %.3f mm\n", rms, lm_mm);
  EXPECT_GE(lm_mm, 0.0);
  EXPECT_LT(lm_mm, 1.0);
  EXPECT_EQ(j["texture_space"]["prototype_frames"].size(), 32u);
  EXPECT_GE(j["texture_space"]["components"].get<int>(), 2);
  EXPECT_GE(j["pdm"]["modes"].get<int>(), 2);
  EXPECT_GT(j["fitting"]["frames"].size(), 100u);
  // The prototypes are refined for the blends by default, and the fit comes closer for it.
  EXPECT_GE(j["fitting"]["prototype_rounds"].get<int>(), 1);
  EXPECT_LT(j["fitting"]["texture_rms_median"].get<double>(),
            j["fitting"]["texture_rms_median_recorded_prototypes"].get<double>());
  // The added vertices' depths are found from both views, and the views agree better for it.
  const auto& multiples = j["pdm"]["vertex_depth_multiples"];
  EXPECT_EQ(multiples.size(), 4u);
  for (const auto& m : multiples) {
    EXPECT_GE(m.get<double>(), -0.5);
    EXPECT_LE(m.get<double>(), 1.5);
  }
  const double depth_before = j["pdm"]["vertex_depth_two_view_mse_before"].get<double>();
  const double depth_after = j["pdm"]["vertex_depth_two_view_mse_after"].get<double>();
  std::printf("two-view colour error of the added vertices' triangles: %.1f -> %.1f\n", depth_before, depth_after);
  EXPECT_GT(depth_before, 0.0);
  EXPECT_LT(depth_after, 0.9 * depth_before);
  // The synthetic corpus has clean plates: the reference's lips and chin are lifted off the set
  // in profile, where the open-mouthed frames show the wall; none in the frontal view.
  const auto& lifted = j["pdm"]["reference_lifted_px"];
  ASSERT_EQ(lifted.size(), 2u);
  std::printf("reference pixels lifted off the set: %d (view 1), %d (view 2)\n", lifted[0].get<int>(), lifted[1].get<int>());
  EXPECT_GE(lifted[0].get<int>(), 0);
  EXPECT_GT(lifted[1].get<int>(), 0);
  EXPECT_EQ(j["trajectory"]["held_out"].size(), 1u);
  EXPECT_FALSE(j["run"]["steps"].empty());
  EXPECT_GT(j["run"]["peak_rss_mb"].get<double>(), 0.0);
  for (const char* png : {"variance_curves", "prototypes_frontal", "prototypes_half_profile", "pdm_modes",
                          "fitted_vs_observed", "masks"})
    EXPECT_TRUE(exists(report + "/" + png + ".png")) << png;
}

// The refined prototypes (the default) against the recorded ones (--prototype-rounds 0): the
// reference prototype is kept as recorded, every other one changes, and the training frames'
// texture fit comes closer by a clear margin. Without memory for the frames' texels
// (--texel-cache-mb 0) the refinement decodes the frames again and writes the same asset.
TEST(ExportEndToEnd, RefinedPrototypesKeepTheReferenceAndFitTheFramesCloser) {
#ifndef FACET_E2E_HAVE_CORPUS
  GTEST_SKIP() << "facet-corpus is not built, so there is no synthetic corpus";
#endif
  ASSERT_TRUE(exists(kCorpus + "/manifest.json")) << "the e2e.synth_small_corpus fixture did not run";
  const std::string out = std::string(FACET_E2E_DIR) + "/export_prototypes";
  ::mkdir(out.c_str(), 0755);
  struct Variant {
    std::string name;
    std::vector<std::string> args;
    std::string glb, log;
    facet::Avatar avatar;
    nlohmann::json report;
  };
  Variant variants[3] = {{"recorded", {"--prototype-rounds", "0"}, {}, {}, {}, {}},
                         {"refined", {}, {}, {}, {}, {}},
                         {"refined_uncached", {"--texel-cache-mb", "0"}, {}, {}, {}, {}}};
  for (Variant& v : variants) {
    v.glb = out + "/" + v.name + ".glb";
    const std::string report = out + "/report_" + v.name;
    std::vector<std::string> cmd = {FACET_EXPORT_BIN, kCorpus, "-o", v.glb, "--report", report, "--hold-out", "1",
                                    "--threads", "2"};
    cmd.insert(cmd.end(), v.args.begin(), v.args.end());
    const ToolRun run = run_tool(cmd, 600);
    ASSERT_EQ(run.exit_code, 0) << v.name << "\n" << run.err;
    v.log = run.err;
    const facet::Error err = facet::Avatar::load_file(v.glb, &v.avatar);
    ASSERT_TRUE(err.ok()) << err.message;
    v.report = nlohmann::json::parse(read_text(report + "/report.json"), nullptr, false);
    ASSERT_FALSE(v.report.is_discarded());
  }
  EXPECT_EQ(line_with(variants[0].log, "prototypes refined for the blends"), "");
  EXPECT_NE(line_with(variants[1].log, "prototypes refined for the blends ("), "") << variants[1].log;
  EXPECT_EQ(line_with(variants[1].log, "decodes the frames again"), "");
  EXPECT_NE(line_with(variants[2].log, "decodes the frames again"), "") << variants[2].log;
  EXPECT_EQ(read_text(variants[1].glb), read_text(variants[2].glb))
      << "the refinement without the texel cache wrote another asset";

  const facet::Avatar& recorded = variants[0].avatar;
  const facet::Avatar& refined = variants[1].avatar;
  ASSERT_EQ(recorded.prototype_count(), refined.prototype_count());
  EXPECT_EQ(variants[0].report["fitting"]["prototype_rounds"].get<int>(), 0);
  const int rounds = variants[1].report["fitting"]["prototype_rounds"].get<int>();
  EXPECT_GE(rounds, 1);
  EXPECT_LE(rounds, 8);
  const uint32_t ref = refined.reference_prototype();
  for (uint32_t view = 0; view < 2; ++view) {
    for (uint32_t i = 0; i < refined.prototype_count(); ++i) {
      const facet::ImageView a = recorded.prototype_image(view, i), b = refined.prototype_image(view, i);
      ASSERT_EQ(a.width_px, b.width_px);
      ASSERT_EQ(a.height_px, b.height_px);
      const size_t n = size_t{a.width_px} * a.height_px * a.channels;
      size_t differ = 0;
      for (size_t k = 0; k < n; ++k) differ += a.pixels[k] != b.pixels[k];
      if (i == ref)
        EXPECT_EQ(differ, 0u) << "view " << view << ": the reference prototype changed";
      else
        EXPECT_GT(differ, n / 100) << "view " << view << " prototype " << i << " barely changed";
    }
  }
  const double before = variants[0].report["fitting"]["texture_rms_median"].get<double>();
  const double after = variants[1].report["fitting"]["texture_rms_median"].get<double>();
  std::printf("training texture RMS median: recorded prototypes %.3f, refined (%d rounds) %.3f\n", before, rounds,
              after);
  EXPECT_LT(after, 0.9 * before);
}

// --head-shell: the rigid part reaches out to the subject's outline and the asset carries
// background frames (the reference frames without what the head draws). At the frontal view the
// frame is still the captured head; turned towards the half-profile camera, the background no
// longer shows a second, captured head: fewer pixels differ from the clean plate than with the
// default asset, whose background is the half-profile reference frame there.
TEST(ExportEndToEnd, HeadShellCarriesTheWholeHeadAndTheBackgroundLeavesItOut) {
#ifndef FACET_E2E_HAVE_CORPUS
  GTEST_SKIP() << "facet-corpus is not built, so there is no synthetic corpus";
#endif
  ASSERT_TRUE(exists(kCorpus + "/manifest.json")) << "the e2e.synth_small_corpus fixture did not run";
  const std::string out = std::string(FACET_E2E_DIR) + "/export_shell";
  ::mkdir(out.c_str(), 0755);
  facet::Avatar plain, shell;
  for (const bool with_shell : {false, true}) {
    const std::string glb = out + (with_shell ? "/shell.glb" : "/plain.glb");
    std::vector<std::string> cmd = {FACET_EXPORT_BIN, kCorpus, "-o", glb, "--hold-out", "1", "--threads", "2", "--quiet"};
    if (with_shell) cmd.push_back("--head-shell");
    const ToolRun run = run_tool(cmd, 600);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const facet::Error err = facet::Avatar::load_file(glb, with_shell ? &shell : &plain);
    ASSERT_TRUE(err.ok()) << err.message;
  }
  EXPECT_FALSE(plain.has_background_frames());
  ASSERT_TRUE(shell.has_background_frames());
  EXPECT_GE(shell.rigid_vertex_count(), plain.rigid_vertex_count() + 32);
  // The background of view 1 is the set where the head is drawn and the reference frame at the
  // image's top-left corner (the set in both).
  const facet::ImageView bg = shell.background_frame(0), ref = shell.reference_frame(0);
  size_t differ = 0;
  for (size_t i = 0; i < size_t{bg.width_px} * bg.height_px * 3; ++i) differ += bg.pixels[i] != ref.pixels[i];
  EXPECT_GT(differ, size_t{bg.width_px} * bg.height_px / 20);
  EXPECT_EQ(bg.pixels[0], ref.pixels[0]);

  auto render = [](const facet::Avatar& a, float yaw) {
    return facet_test::synthesize(a, facet_test::reference_parameters(a), {yaw, 0.0f, 0.0f}, a.capture_camera(0), 3,
                                  true, true);
  };
  // Frontal: the reference frame again (PSNR over the whole frame).
  const std::vector<uint8_t> front = render(shell, 0.0f);
  double se = 0;
  for (size_t i = 0; i < front.size(); ++i) se += (front[i] - ref.pixels[i]) * double(front[i] - ref.pixels[i]);
  const double psnr = 10 * std::log10(255.0 * 255.0 * front.size() / std::max(se, 1.0));
  // Turned a third of a radian past halfway to the half-profile camera: pixels unlike the set.
  const facet::ImageView plate = shell.background_frame(0);
  auto unlike_set = [&](const std::vector<uint8_t>& img) {
    size_t n = 0;
    for (size_t i = 0; i + 2 < img.size(); i += 3) {
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(img[i + c]) - int(plate.pixels[i + c])));
      n += d > 16;
    }
    return n;
  };
  const float turned = -0.6f;
  const size_t head_plain = unlike_set(render(plain, turned)), head_shell = unlike_set(render(shell, turned));
  std::printf("head shell: frontal PSNR %.2f dB; at yaw %.1f rad, %zu px unlike the set (default asset %zu)\n", psnr,
              turned, head_shell, head_plain);
  EXPECT_GT(psnr, 32.0);
  EXPECT_LT(head_shell, 0.9 * static_cast<double>(head_plain));
}

TEST(ExportEndToEnd, DominanceModeIsChecked) {
  const std::string dir = std::string(FACET_E2E_DIR) + "/dominance_usage";
  ::mkdir(FACET_E2E_DIR, 0755);
  const ToolRun run = run_tool({FACET_EXPORT_BIN, dir, "-o", dir + "/out.glb", "--dominance", "maybe"}, 30);
  EXPECT_EQ(run.exit_code, 64) << run.err;
  EXPECT_NE(run.err.find("--dominance needs auto, on or off"), std::string::npos) << run.err;
  const ToolRun none = run_tool({FACET_EXPORT_BIN, dir, "-o", dir + "/out.glb", "--dominance"}, 30);
  EXPECT_EQ(none.exit_code, 64) << none.err;
}

TEST(ExportEndToEnd, RefusesABrokenCorpusWithTheChecksMessages) {
  const std::string dir = std::string(FACET_E2E_DIR) + "/broken_corpus";
  ::mkdir(FACET_E2E_DIR, 0755);
  ::mkdir(dir.c_str(), 0755);
  {
    std::ofstream m(dir + "/manifest.json");
    m << "{\"format_version\": 1, \"subject\": \"x\"}";
  }
  const std::string glb = dir + "/out.glb";
  const ToolRun run = run_tool({FACET_EXPORT_BIN, dir, "-o", glb}, 60);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("corpus"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("manifest.json"), std::string::npos) << run.err;
  EXPECT_FALSE(exists(glb));
  const ToolRun missing = run_tool({FACET_EXPORT_BIN, dir + "/does-not-exist", "-o", glb}, 60);
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_FALSE(exists(glb));
}

namespace {

// A corpus folder that is kCorpus with some entries left out or replaced: every other top-level
// entry is a symbolic link into kCorpus (the frames are not copied).
std::string corpus_variant(const std::string& name, const std::vector<std::string>& leave_out) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(FACET_E2E_DIR) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const fs::directory_entry& e : fs::directory_iterator(kCorpus)) {
    const std::string n = e.path().filename().string();
    if (std::find(leave_out.begin(), leave_out.end(), n) == leave_out.end())
      fs::create_directory_symlink(fs::absolute(e.path()), dir / n);
  }
  return dir.string();
}

}  // namespace

// Where the results go is checked before any work: the training is not run to fail at its end.
TEST(ExportEndToEnd, RefusesWhereTheResultsCannotGoBeforeAnyWork) {
  const std::string dir = std::string(FACET_E2E_DIR) + "/outputs";
  ::mkdir(FACET_E2E_DIR, 0755);
  ::mkdir(dir.c_str(), 0755);
  { std::ofstream f(dir + "/a_file"); f << "x"; }
  struct Case {
    std::vector<std::string> args;
    std::string want;
  };
  for (const Case& c : std::vector<Case>{
           {{"-o", dir + "/no/such/folder/out.glb", "--report", dir + "/new_report/a"},
            "of -o " + dir + "/no/such/folder/out.glb does not exist"},
           {{"-o", dir + "/"}, "/ is a folder; -o names the asset file"},
           {{"-o", dir}, dir + " is a folder; -o names the asset file"},
           {{"-o", dir + "/out.glb", "--report", dir + "/a_file"}, "--report " + dir + "/a_file exists and is not a folder"}}) {
    std::vector<std::string> cmd = {FACET_EXPORT_BIN, kCorpus};
    cmd.insert(cmd.end(), c.args.begin(), c.args.end());
    const ToolRun run = run_tool(cmd, 60);
    EXPECT_EQ(run.exit_code, 1) << run.err;
    EXPECT_NE(run.err.find(c.want), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find("[corpus]"), std::string::npos) << "the corpus step ran first:\n" << run.err;
  }
  EXPECT_FALSE(exists(dir + "/out.glb"));
  EXPECT_FALSE(exists(dir + "/new_report")) << "a refused export made its report folder";
}

TEST(ExportEndToEnd, HeadShellWithoutCleanPlatesIsRefused) {
#ifndef FACET_E2E_HAVE_CORPUS
  GTEST_SKIP() << "facet-corpus is not built, so there is no synthetic corpus";
#endif
  ASSERT_TRUE(exists(kCorpus + "/plates")) << "the synthetic corpus has clean plates";
  const std::string c = corpus_variant("no_plates", {"plates"});
  const ToolRun run = run_tool({FACET_EXPORT_BIN, c, "-o", c + "/out.glb", "--head-shell"}, 120);
  EXPECT_EQ(run.exit_code, 1) << run.err;   // the corpus is fine; the option asks what it cannot give
  EXPECT_NE(run.err.find("--head-shell needs a clean plate of both views"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("[calibration]"), std::string::npos) << run.err;
  EXPECT_FALSE(exists(c + "/out.glb"));
}

// A calibration off metres by a factor the baseline's range lets through (a tenth: 6 cm) is
// caught by the size of the face it triangulates.
TEST(ExportEndToEnd, AFaceOfTheWrongSizeIsRefused) {
#ifndef FACET_E2E_HAVE_CORPUS
  GTEST_SKIP() << "facet-corpus is not built, so there is no synthetic corpus";
#endif
  const std::string c = corpus_variant("tenth_scale", {"calibration.yml"});
  std::string yml = read_text(kCorpus + "/calibration.yml");
  const size_t block = yml.find("\nT: ");
  ASSERT_NE(block, std::string::npos);
  const size_t from = yml.find("data: [", block) + 7, to = yml.find("]", from);
  std::stringstream in(yml.substr(from, to - from));
  std::string scaled, item;
  while (std::getline(in, item, ','))
    scaled += (scaled.empty() ? " " : ", ") + std::to_string(0.1 * std::stod(item));
  yml.replace(from, to - from, scaled + " ");
  { std::ofstream f(c + "/calibration.yml"); f << yml; }
  const ToolRun run = run_tool({FACET_EXPORT_BIN, c, "-o", c + "/out.glb", "--threads", "2"}, 300);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("outer eye corners are"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("is not in metres"), std::string::npos) << run.err;
  EXPECT_FALSE(exists(c + "/out.glb"));
}
