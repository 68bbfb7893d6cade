// The corpus reader on a small hand-written corpus: every file type read back, and the parsers'
// messages on malformed input.
#include <gtest/gtest.h>

#include "corpus_fixture.h"
#include "facet/exporter/corpus.h"

namespace facet::exporter {
namespace {

using testing::MiniCorpus;

TEST(CorpusReader, OpensManifestAndUtterances) {
  MiniCorpus c("open");
  Corpus corpus;
  const format::Error e = Corpus::open(c.dir(), &corpus);
  ASSERT_TRUE(e.ok()) << e.to_string();
  const CorpusManifest& m = corpus.manifest();
  EXPECT_EQ(m.subject, "test subject");
  EXPECT_EQ(m.frame_count, 10u);
  EXPECT_DOUBLE_EQ(m.frame_rate_hz, 25.0);
  EXPECT_EQ(m.phoneme_set, PhonemeSet::kEspeakNg);
  ASSERT_EQ(m.views.size(), 2u);
  EXPECT_EQ(m.views[1].name, "half_profile");
  EXPECT_DOUBLE_EQ(m.views[1].yaw_deg, 45.0);
  EXPECT_EQ(m.chessboard.inner_cols, 9u);
  EXPECT_EQ(m.chessboard.inner_rows, 6u);
  ASSERT_EQ(corpus.utterances().size(), 2u);
  const Utterance& u1 = corpus.utterances()[0];
  EXPECT_EQ(u1.id, "u1");
  EXPECT_EQ(u1.first_frame, 0u);
  EXPECT_EQ(u1.last_frame, 4u);
  EXPECT_EQ(u1.audio_path, "audio/u1.wav");
  EXPECT_EQ(u1.text, "Hello there.");
  EXPECT_EQ(u1.lab_path, "alignments/u1.lab");
  EXPECT_EQ(u1.textgrid_path, "alignments/u1.TextGrid");
  EXPECT_EQ(u1.line, 2u);
  const Utterance& u2 = corpus.utterances()[1];
  EXPECT_TRUE(u2.audio_path.empty());
  EXPECT_TRUE(u2.textgrid_path.empty());
  EXPECT_EQ(u2.line, 4u);   // the comment line is counted
}

TEST(CorpusReader, LoadsFramesLandmarksAlignmentsCalibrationAndTruth) {
  MiniCorpus c("load");
  Corpus corpus;
  ASSERT_TRUE(Corpus::open(c.dir(), &corpus).ok());
  cv::Mat img;
  ASSERT_TRUE(corpus.load_image(7, 1, &img).ok());
  EXPECT_EQ(img.cols, 64);
  EXPECT_EQ(img.rows, 48);
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(corpus.load_image(10, 0, &img).code, format::ErrorCode::kIndexOutOfRange);

  ASSERT_TRUE(corpus.has_landmarks(3, 0));
  FrameLandmarks lm;
  ASSERT_TRUE(corpus.load_landmarks(3, 0, &lm).ok());
  ASSERT_EQ(lm.points.size(), 68u);
  EXPECT_FLOAT_EQ(lm.points[0].x_px, 10.75f);
  EXPECT_FLOAT_EQ(lm.points[11].y_px, 12.0f);
  EXPECT_TRUE(lm.points[59].visible);
  EXPECT_FALSE(lm.points[60].visible);

  std::vector<TimedPhoneme> phones;
  ASSERT_TRUE(corpus.load_alignment(corpus.utterances()[0], &phones).ok());
  ASSERT_EQ(phones.size(), 4u);
  EXPECT_EQ(phones[0].symbol, "sil");
  EXPECT_EQ(phones[1].symbol, "h");
  EXPECT_NEAR(phones[3].end_s, 0.2, 1e-9);

  StereoCalibration cal;
  ASSERT_TRUE(corpus.load_calibration(&cal).ok());
  EXPECT_DOUBLE_EQ(cal.K1.at<double>(0, 2), 31.5);
  EXPECT_NEAR(cal.R.at<double>(0, 2), -0.7071067811865476, 1e-12);
  EXPECT_NEAR(cal.T.at<double>(0, 0), 0.565685424949238, 1e-12);
  EXPECT_EQ(cal.image_size2, cv::Size(64, 48));
  EXPECT_DOUBLE_EQ(cal.rms_px, 0.25);

  const std::vector<ChessboardPair> pairs = corpus.chessboard_pairs();
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[1].view1_path, "chessboard/view1/02.png");

  ASSERT_TRUE(corpus.has_truth());
  std::array<TruthCamera, 2> cams;
  ASSERT_TRUE(corpus.load_truth_cameras(&cams).ok());
  EXPECT_DOUBLE_EQ(cams[1].yaw_deg, 45.0);
  EXPECT_DOUBLE_EQ(cams[0].camera.fx_px, 100.0);
  EXPECT_DOUBLE_EQ(cams[0].camera.t[2], 0.8);
  std::vector<TruthFrame> truth;
  ASSERT_TRUE(corpus.load_truth_frames(&truth).ok());
  ASSERT_EQ(truth.size(), 10u);
  EXPECT_DOUBLE_EQ(truth[4].roll_rad, 0.03);
  EXPECT_FLOAT_EQ(truth[4].articulation.teeth_show, 0.6f);
  EXPECT_FLOAT_EQ(truth[4].landmarks_m[67][0], 0.067f);
  std::vector<NovelView> novel;
  ASSERT_TRUE(corpus.load_novel_views(&novel).ok());
  ASSERT_EQ(novel.size(), 1u);
  EXPECT_EQ(novel[0].utterance_id, "u2");
  EXPECT_DOUBLE_EQ(novel[0].camera.yaw_deg, 30.0);
  EXPECT_EQ(novel[0].first_frame, 5u);
  EXPECT_EQ(novel[0].last_frame, 9u);
}

TEST(CorpusReader, FallsBackToTheTextGrid) {
  MiniCorpus c("textgrid");
  c.remove("alignments/u1.lab");
  Corpus corpus;
  ASSERT_TRUE(Corpus::open(c.dir(), &corpus).ok());
  std::vector<TimedPhoneme> phones;
  ASSERT_TRUE(corpus.load_alignment(corpus.utterances()[0], &phones).ok());
  ASSERT_EQ(phones.size(), 2u);
  EXPECT_EQ(phones[0].symbol, "sil");
  EXPECT_EQ(phones[1].symbol, "oU");
}

TEST(CorpusReader, ManifestErrorsNameTheProblem) {
  MiniCorpus c("manifest");
  Corpus corpus;
  c.write("manifest.json", "{\n  \"format\": \"facet-corpus\",\n  \"format_version\": 1,\n  oops\n}\n");
  format::Error e = Corpus::open(c.dir(), &corpus);
  EXPECT_EQ(e.code, format::ErrorCode::kJsonParse);
  EXPECT_EQ(e.pointer, "manifest.json:4");
  c.write("manifest.json", R"({"format": "facet-corpus", "format_version": 2})");
  e = Corpus::open(c.dir(), &corpus);
  EXPECT_EQ(e.code, format::ErrorCode::kUnsupportedVersion);
  c.write("manifest.json", R"({"format": "facet-corpus", "format_version": 1, "subject": "x", "frame_rate_hz": 25})");
  e = Corpus::open(c.dir(), &corpus);
  EXPECT_EQ(e.code, format::ErrorCode::kMissingProperty);
  EXPECT_NE(e.message.find("frame_count"), std::string::npos) << e.message;
  c.remove("manifest.json");
  EXPECT_EQ(Corpus::open(c.dir(), &corpus).code, format::ErrorCode::kIoError);
}

TEST(CorpusReader, UtteranceListErrorsNameTheLine) {
  MiniCorpus c("utterances");
  c.write("utterances.tsv", "id\tfirst_frame\tlast_frame\taudio\ttext\nu1\t0\t4\t-\tok\nu2\t9\tx\t-\tbad\n");
  Corpus corpus;
  const format::Error e = Corpus::open(c.dir(), &corpus);
  EXPECT_EQ(e.code, format::ErrorCode::kInvalidValue);
  EXPECT_EQ(e.pointer, "utterances.tsv:3");
}

TEST(Pts, ParsesAndRoundTrips) {
  FrameLandmarks lm;
  lm.points.resize(68);
  for (int k = 0; k < 68; ++k) {
    lm.points[k].x_px = 1.5f * k;
    lm.points[k].y_px = 100.25f - k;
    lm.points[k].visible = k % 3 != 0;
  }
  FrameLandmarks back;
  const std::string text = write_pts(lm);
  ASSERT_TRUE(parse_pts(text, "a.pts", &back).ok());
  ASSERT_EQ(back.points.size(), 68u);
  for (int k = 0; k < 68; ++k) {
    EXPECT_FLOAT_EQ(back.points[k].x_px, lm.points[k].x_px);
    EXPECT_FLOAT_EQ(back.points[k].y_px, lm.points[k].y_px);
    EXPECT_EQ(back.points[k].visible, lm.points[k].visible);
  }
  // Classic iBUG files have two columns: every point visible.
  std::string two = "version: 1\nn_points: 68\n{\n";
  for (int k = 0; k < 68; ++k) two += "3 4\n";
  two += "}\n";
  ASSERT_TRUE(parse_pts(two, "b.pts", &back).ok());
  EXPECT_TRUE(back.points[5].visible);
}

TEST(Pts, MalformedFilesNameTheLine) {
  std::string body;
  for (int k = 0; k < 68; ++k) body += "3 4\n";
  FrameLandmarks lm;
  format::Error e = parse_pts("version: 2\nn_points: 68\n{\n" + body + "}\n", "x.pts", &lm);
  EXPECT_EQ(e.pointer, "x.pts:1");
  e = parse_pts("version: 1\nn_points: 67\n{\n" + body + "}\n", "x.pts", &lm);
  EXPECT_EQ(e.pointer, "x.pts:2");
  std::string bad = body;
  bad.replace(bad.find("3 4\n", 4 * 10), 4, "3 y\n");
  e = parse_pts("version: 1\nn_points: 68\n{\n" + bad + "}\n", "x.pts", &lm);
  EXPECT_EQ(e.pointer, "x.pts:14");
  EXPECT_NE(e.message.find("malformed"), std::string::npos);
  e = parse_pts("version: 1\nn_points: 68\n{\n" + body.substr(0, body.size() - 4) + "}\n", "x.pts", &lm);
  EXPECT_NE(e.message.find("67 points"), std::string::npos) << e.message;
  e = parse_pts("version: 1\nn_points: 68\n{\n" + body, "x.pts", &lm);
  EXPECT_NE(e.message.find("before '}'"), std::string::npos) << e.message;
  e = parse_pts("version: 1\nn_points: 68\n{\n3 4 2\n" + body + "}\n", "x.pts", &lm);
  EXPECT_EQ(e.pointer, "x.pts:4");
  EXPECT_TRUE(lm.points.empty());
}

TEST(PhonemeSymbols, KnowsEachSet) {
  EXPECT_TRUE(is_known_phoneme(PhonemeSet::kEspeakNg, "en", "aI"));
  EXPECT_TRUE(is_known_phoneme(PhonemeSet::kEspeakNg, "en", "sil"));
  EXPECT_FALSE(is_known_phoneme(PhonemeSet::kEspeakNg, "en", "AA1"));
  EXPECT_TRUE(is_known_phoneme(PhonemeSet::kEspeakNg, "cmn", "tS;h"));
  EXPECT_FALSE(is_known_phoneme(PhonemeSet::kEspeakNg, "cmn", "aI"));
  EXPECT_TRUE(is_known_phoneme(PhonemeSet::kArpabet, "en", "AA1"));
  EXPECT_TRUE(is_known_phoneme(PhonemeSet::kArpabet, "en", "HH"));
  EXPECT_FALSE(is_known_phoneme(PhonemeSet::kArpabet, "en", "QQ"));
}

}  // namespace
}  // namespace facet::exporter
