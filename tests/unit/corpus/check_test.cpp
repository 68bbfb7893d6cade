// check_corpus on the hand-written corpus: clean when intact, and each kind of damage reported with
// its file and line.
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/core.hpp>

#include "corpus_fixture.h"
#include "facet/exporter/corpus.h"

namespace facet::exporter {
namespace {

using testing::has_problem;
using testing::join;
using testing::MiniCorpus;

TEST(CorpusCheck, CleanCorpusHasNoProblems) {
  MiniCorpus c("clean");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 0) << join(p);
  EXPECT_TRUE(p.empty()) << join(p);
  EXPECT_EQ(c.check(&p, false), 0) << join(p);
}

TEST(CorpusCheck, UnreadableManifestIsStatus2) {
  MiniCorpus c("unreadable");
  std::vector<std::string> p;
  c.write("manifest.json", "{ \"format\": ");
  EXPECT_EQ(c.check(&p), 2);
  EXPECT_TRUE(has_problem(p, "manifest.json:1:", "not valid JSON")) << join(p);
  c.remove("manifest.json");
  EXPECT_EQ(c.check(&p), 2);
  EXPECT_TRUE(has_problem(p, "manifest.json:", "cannot read")) << join(p);
}

TEST(CorpusCheck, MissingAndExtraFrames) {
  MiniCorpus c("frames");
  c.remove("frames/view0/000003.png");
  c.remove("frames/view0/000004.png");
  c.write_image("frames/view1/000010.png", 64, 48);
  c.write("frames/view1/notes.txt", "x");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "frames/view0:", "frames 3-4 missing")) << join(p);
  EXPECT_TRUE(has_problem(p, "frames/view1/000010.png:", "extra file")) << join(p);
  EXPECT_TRUE(has_problem(p, "frames/view1/notes.txt:", "extra file")) << join(p);
  EXPECT_TRUE(has_problem(p, "manifest.json:", "views disagree in frame count: view 0 has 8 frames, view 1 has 10"))
      << join(p);
}

TEST(CorpusCheck, FramesOfTheWrongSizeOrUndecodable) {
  MiniCorpus c("size");
  c.write_image("frames/view1/000002.png", 32, 24);
  c.write("frames/view0/000006.png", "not a png at all");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "frames/view1/000002.png:", "image is 32x24, view 1 is 64x48")) << join(p);
  EXPECT_TRUE(has_problem(p, "frames/view0/000006.png:", "does not decode")) << join(p);
  // The quick check reads the PNG header only, and finds the same problems.
  EXPECT_EQ(c.check(&p, false), 1);
  EXPECT_TRUE(has_problem(p, "frames/view1/000002.png:", "image is 32x24")) << join(p);
  EXPECT_TRUE(has_problem(p, "frames/view0/000006.png:", "does not decode")) << join(p);
}

TEST(CorpusCheck, CleanPlatesOfTheWrongSizeOrUndecodable) {
  MiniCorpus c("plates");
  std::filesystem::create_directories(c.path("plates"));
  c.write_image("plates/view0.png", 64, 48);
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 0) << join(p);   // a plate of the view's size is accepted
  c.write_image("plates/view0.png", 32, 24);
  c.write("plates/view1.png", "not a png at all");
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "plates/view0.png:", "clean plate is 32x24, view 0 is 64x48")) << join(p);
  EXPECT_TRUE(has_problem(p, "plates/view1.png:", "clean plate does not decode")) << join(p);
  // The reader refuses them as it refuses such frames.
  Corpus corpus;
  ASSERT_TRUE(Corpus::open(c.dir(), &corpus).ok());
  cv::Mat img;
  EXPECT_EQ(corpus.load_plate(0, &img).code, format::ErrorCode::kImageSize);
  EXPECT_EQ(corpus.load_plate(1, &img).code, format::ErrorCode::kImageDecode);
}

TEST(CorpusCheck, MalformedLandmarksWithLine) {
  MiniCorpus c("pts");
  std::string pts = c.read("landmarks/view0/000002.pts");
  pts.replace(pts.find("\n", pts.find("{")) + 1, 0, "1 2 3 4\n");   // an extra 4-field line as line 4
  c.write("landmarks/view0/000002.pts", pts);
  c.write("landmarks/view1/000005.pts", "version: 1\nn_points:  5\n{\n}\n");
  c.remove("landmarks/view1/000008.pts");
  std::string far = c.read("landmarks/view0/000009.pts");
  const size_t first = far.find("\n", far.find("{")) + 1;   // the first point, line 4
  far.replace(first, far.find("\n", first) - first, "5000 10 1");
  c.write("landmarks/view0/000009.pts", far);
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "landmarks/view0/000002.pts:4:", "expected 'x y' or 'x y visible'")) << join(p);
  EXPECT_TRUE(has_problem(p, "landmarks/view1/000005.pts:2:", "n_points is 5")) << join(p);
  EXPECT_TRUE(has_problem(p, "landmarks/view1:", "frame 8 has landmarks in view 0 but not in view 1")) << join(p);
  EXPECT_TRUE(has_problem(p, "landmarks/view0/000009.pts:4:", "landmark 0 lies far outside the image")) << join(p);
}

TEST(CorpusCheck, MalformedAlignmentsWithLine) {
  MiniCorpus c("lab");
  c.write("alignments/u1.lab", "0 500000 sil\n500000 oops h\n");
  c.write("alignments/u2.lab", "0 1000000 s\n\n900000 2000000 i:\n");
  std::string tg = c.read("alignments/u1.TextGrid");
  tg.replace(tg.find("xmax = 0.1"), 10, "xmax = 0.1q");
  c.write("alignments/u1.TextGrid", tg);
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "alignments/u1.lab:2:", "malformed end time 'oops'")) << join(p);
  EXPECT_TRUE(has_problem(p, "alignments/u2.lab:3:", "overlaps the previous one")) << join(p);
  EXPECT_TRUE(has_problem(p, "alignments/u1.TextGrid:17:", "malformed number '0.1q'")) << join(p);
}

TEST(CorpusCheck, UnsortedIntervalsWithLine) {
  MiniCorpus c("unsorted");
  c.write("alignments/u2.lab", "1000000 2000000 i:\n0 1000000 s\n");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "alignments/u2.lab:2:", "not sorted")) << join(p);
}

TEST(CorpusCheck, AlignmentPastTheLastFrameAndUnknownSymbols) {
  MiniCorpus c("past");
  c.write("alignments/u2.lab", "0 1000000 s\n1000000 2000000 AA1\n2000000 3500000 i:\n");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "alignments/u2.lab:3:", "alignment ends at 0.350 s, past the last frame of utterance 'u2'"))
      << join(p);
  EXPECT_TRUE(has_problem(p, "alignments/u2.lab:2:", "unknown phoneme symbol 'AA1'")) << join(p);
}

TEST(CorpusCheck, UtteranceListProblemsWithLine) {
  MiniCorpus c("utt");
  c.write("utterances.tsv",
          "id\tfirst_frame\tlast_frame\taudio\ttext\n"
          "u1\t0\t4\taudio/u1.wav\tHello there.\n"
          "u2\t3\t12\t-\tSee you.\n"
          "u1\t6\t7\t-\tagain\n"
          "bad id\t8\t9\t-\tx\n"
          "u3\t9\t8\t-\tbackwards\n"
          "u4\t8\n");
  c.write("alignments/u3.lab", "0 100000 s\n");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "utterances.tsv:3:", "ends at frame 12, past the last frame 9")) << join(p);
  EXPECT_TRUE(has_problem(p, "utterances.tsv:3:", "overlaps utterance 'u1'")) << join(p);
  EXPECT_TRUE(has_problem(p, "utterances.tsv:4:", "duplicate utterance id 'u1'")) << join(p);
  EXPECT_TRUE(has_problem(p, "utterances.tsv:5:", "utterance id 'bad id'")) << join(p);
  EXPECT_TRUE(has_problem(p, "utterances.tsv:6:", "before first_frame")) << join(p);
  EXPECT_TRUE(has_problem(p, "utterances.tsv:7:", "expected 5 tab-separated fields")) << join(p);
  EXPECT_TRUE(has_problem(p, "alignments/u3.lab:", "extra file")) << join(p);
}

TEST(CorpusCheck, UtteranceWithoutAlignmentAndBadAudio) {
  MiniCorpus c("audio");
  c.remove("alignments/u2.lab");
  c.write("audio/u1.wav", "RIFF....WAVEjunk");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "utterances.tsv:4:", "utterance 'u2' has no alignment")) << join(p);
  EXPECT_TRUE(has_problem(p, "audio/u1.wav:", "not a PCM WAVE file")) << join(p);
}

TEST(CorpusCheck, CalibrationThatDoesNotParse) {
  MiniCorpus c("calib");
  c.write("calibration.yml", "%YAML:1.0\n---\nK1: [ 1, 2\n");
  c.remove("chessboard/view1/02.png");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "calibration.yml:", "")) << join(p);
  EXPECT_TRUE(has_problem(p, "chessboard/view0/02.png:", "no pair")) << join(p);
}

TEST(CorpusCheck, CalibrationWithWrongShapesOrSizes) {
  MiniCorpus c("calib_shape");
  std::string cal = c.read("calibration.yml");
  cal.replace(cal.find("image_size2: [ 64, 48 ]"), 23, "image_size2: [ 32, 48 ]");
  const size_t r = cal.find("R: !!opencv-matrix");
  cal.replace(cal.find("data: [ 0.707", r), 13, "data: [ 0.907");
  c.write("calibration.yml", cal);
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "calibration.yml:", "'R' is not a rotation matrix")) << join(p);
  cal = c.read("calibration.yml");
  cal.replace(cal.find("data: [ 0.907"), 13, "data: [ 0.707");
  c.write("calibration.yml", cal);
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "calibration.yml:", "image_size2 32x48 differs from view 1's frames")) << join(p);
}

TEST(CorpusCheck, TruthProblems) {
  MiniCorpus c("truth");
  std::string csv = c.read("truth/frames.csv");
  const size_t third = csv.find('\n', csv.find('\n', csv.find('\n') + 1) + 1);   // end of line 3
  csv.insert(csv.rfind(',', third) + 1, "x");
  c.write("truth/frames.csv", csv);
  c.remove("truth/novel/u2_yaw30/000007.png");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "truth/frames.csv:3:", "malformed number in column 218")) << join(p);
  EXPECT_TRUE(has_problem(p, "truth/novel/u2_yaw30:", "frame 7 missing")) << join(p);
}

TEST(CorpusCheck, ReportsEveryProblemAtOnce) {
  MiniCorpus c("many");
  c.remove("frames/view0/000001.png");
  c.write("alignments/u2.lab", "0 1000000 s\n1000000 2000000 QQ\n");
  c.write("calibration.yml", "not yaml: [");
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "frames/view0:", "frame 1 missing")) << join(p);
  EXPECT_TRUE(has_problem(p, "alignments/u2.lab:2:", "unknown phoneme symbol 'QQ'")) << join(p);
  EXPECT_TRUE(has_problem(p, "calibration.yml:", "")) << join(p);
  EXPECT_GE(p.size(), 4u) << join(p);   // + the view frame-count disagreement
}


// Mistakes that used to pass silently: a misspelt optional key (its default was used), a language
// without a phoneme inventory, sizes in millimetres.
TEST(CorpusCheck, UnknownKeysLanguagesAndMillimetresAreRefused) {
  MiniCorpus c("strict");
  const std::string manifest = c.read("manifest.json");
  struct Case {
    std::string from, to, where, want;
  };
  for (const Case& k : std::vector<Case>{
           {"\"calibration\": \"calibration.yml\"", "\"calibraton\": \"calibration.yml\"", "manifest.json:",
            "unknown property 'calibraton' (did you mean 'calibration'?)"},
           {"\"yaw_deg\": 45", "\"yaw\": 45", "manifest.json views[1]:", "unknown property 'yaw'"},
           {"\"square_m\": 0.025", "\"square_mm\": 25", "manifest.json chessboard:",
            "unknown property 'square_mm' (did you mean 'square_m'?)"},
           {"\"square_m\": 0.025", "\"square_m\": 25", "manifest.json chessboard:", "square_m' is the square's side in metres"},
           {"\"language\": \"en\"", "\"language\": \"de\"", "manifest.json:",
            "'language' must be \"en\" or \"cmn\", not \"de\""}}) {
    std::string m = manifest;
    const size_t at = m.find(k.from);
    ASSERT_NE(at, std::string::npos) << k.from;
    c.write("manifest.json", m.replace(at, k.from.size(), k.to));
    std::vector<std::string> p;
    EXPECT_EQ(c.check(&p), 2) << k.to;
    EXPECT_TRUE(has_problem(p, k.where, k.want)) << join(p);
  }
  c.write("manifest.json", manifest);
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 0) << join(p);
}

TEST(CorpusCheck, ACalibrationInMillimetresOrWithoutBaseline) {
  MiniCorpus c("baseline");
  const std::string yml = c.read("calibration.yml");
  // The data of the matrix T: between "data: [ " and " ]" after "T: ".
  const size_t block = yml.find("\nT: ");
  ASSERT_NE(block, std::string::npos);
  const size_t from = yml.find("data: [ ", block) + 8, to_end = yml.find(" ]", from);
  const std::string t = yml.substr(from, to_end - from);
  std::vector<std::string> p;
  for (const auto& [to, want] : std::vector<std::pair<std::string, std::string>>{
           {"565.68542494923801, 0, 234.31457505076199", "(is the calibration in millimetres?)"},
           {"0, 0, 0", "the baseline |T| is 0"},
           {"0.0005, 0, 0", "under the 1 cm"}}) {
    std::string y = yml;
    y.replace(y.find(t), t.size(), to);
    c.write("calibration.yml", y);
    EXPECT_EQ(c.check(&p), 1) << to;
    EXPECT_TRUE(has_problem(p, "calibration.yml:", want)) << join(p);
  }
  EXPECT_EQ(baseline_problem(0.6), "");
}

TEST(CorpusCheck, AByteOrderMarkInTheUtteranceList) {
  MiniCorpus c("bom");
  c.write("utterances.tsv", "\xEF\xBB\xBF" + c.read("utterances.tsv"));
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 0) << join(p);
}

TEST(CorpusCheck, EveryFrameOfAWrongSizeIsCounted) {
  MiniCorpus c("allsizes");
  std::string m = c.read("manifest.json");
  // 30 frames of view 1 at another size than the manifest says: 20 listed, the rest counted.
  m.replace(m.find("\"frame_count\": 10"), 17, "\"frame_count\": 30");
  c.write("manifest.json", m);
  for (int f = 10; f < 30; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", f);
    for (int v = 0; v < 2; ++v) c.write_image("frames/view" + std::to_string(v) + "/" + name + ".png", 64, 48);
  }
  for (int f = 0; f < 30; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", f);
    c.write_image(std::string("frames/view1/") + name + ".png", 32, 24);
  }
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "frames/view1:", "and 10 more frame(s) of view 1 not 64x48")) << join(p);
}


TEST(CorpusCheck, AMissingFrameFolderIsNamedOnce) {
  MiniCorpus c("nofolder");
  std::filesystem::remove_all(c.path("frames/view1"));
  std::vector<std::string> p;
  EXPECT_EQ(c.check(&p), 1);
  EXPECT_TRUE(has_problem(p, "frames/view1:", "the frame folder of view 1 does not exist")) << join(p);
  EXPECT_FALSE(has_problem(p, "frames/view1:", "missing")) << join(p);
}

}  // namespace
}  // namespace facet::exporter
