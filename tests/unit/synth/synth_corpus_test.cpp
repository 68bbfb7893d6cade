// synthesize_corpus end to end on small corpora: the checker accepts them, facet::corpus reads them
// back, the truth agrees with the landmarks, the calibration and the chessboards; landmarks lie on
// the rendered features; same options give the same bytes whatever the thread count.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgcodecs.hpp>

#include "facet/exporter/corpus.h"
#include "facet/exporter/synth.h"

namespace facet::exporter {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  return (fs::temp_directory_path() / ("facet_synth_test_" + name + "_" + std::to_string(::getpid()))).string();
}

std::string problems_text(const std::vector<CorpusProblem>& p) {
  std::string s;
  for (const CorpusProblem& q : p) s += q.to_string() + "\n";
  return s;
}

// Pixel of a model-space truth landmark in a truth camera at a frame's pose.
cv::Point2d project(const TruthCamera& cam, const TruthFrame& f, const std::array<float, 3>& L) {
  const double cy = std::cos(f.yaw_rad), sy = std::sin(f.yaw_rad), cp = std::cos(f.pitch_rad), sp = std::sin(f.pitch_rad);
  const double cr = std::cos(f.roll_rad), sr = std::sin(f.roll_rad);
  const cv::Matx33d Ry(cy, 0, sy, 0, 1, 0, -sy, 0, cy), Rx(1, 0, 0, 0, cp, -sp, 0, sp, cp), Rz(cr, -sr, 0, sr, cr, 0, 0, 0, 1);
  const cv::Vec3d world = Ry * Rx * Rz * cv::Vec3d(L[0], L[1], L[2]) +
                          cv::Vec3d(f.translation_m[0], f.translation_m[1], f.translation_m[2]);
  const cv::Matx33d R(cam.camera.R.data());
  const cv::Vec3d c = R * world + cv::Vec3d(cam.camera.t[0], cam.camera.t[1], cam.camera.t[2]);
  return {cam.camera.fx_px * c[0] / c[2] + cam.camera.cx_px, cam.camera.fy_px * c[1] / c[2] + cam.camera.cy_px};
}

// One corpus per configuration, written once for the whole test program.
const std::string& corpus_dir(const std::string& which) {
  static std::map<std::string, std::string> dirs;
  auto it = dirs.find(which);
  if (it != dirs.end()) return it->second;
  SynthOptions o;
  o.out_dir = temp_dir(which);
  o.width_px = 320;
  o.height_px = 240;
  o.threads = 2;
  if (which == "main") {            // two built-in sentences with every part
    o.seed = 3;
    o.sentences = 2;
    o.novel_view_utterances = 1;
    o.chessboard_poses = 6;
  } else if (which == "exact") {    // no landmark noise, lossless frames
    o.texts = {"Open wide and say ah."};
    o.sentences = 1;
    o.landmark_noise_px = 0;
    o.novel_view_utterances = 0;
    o.chessboard_poses = 0;
    o.image_format = "png";
  } else if (which == "mandarin") {
    o.texts = {"ni3 hao3, xie4 xie5."};
    o.language = "cmn";
    o.sentences = 1;
    o.width_px = 160;
    o.height_px = 120;
    o.novel_view_utterances = 0;
    o.chessboard_poses = 0;
  }
  const format::Error e = synthesize_corpus(o);
  EXPECT_TRUE(e.ok()) << e.to_string();
  return dirs[which] = o.out_dir;
}

void remove_corpus(const char* which) {
  std::error_code ec;
  fs::remove_all(temp_dir(which), ec);
}

void checker_accepts(const char* which) {
  std::vector<CorpusProblem> problems;
  EXPECT_EQ(check_corpus(corpus_dir(which), CheckOptions{}, &problems), 0) << which << "\n" << problems_text(problems);
}

void reader_reads_it_back() {
  Corpus c;
  const format::Error e = Corpus::open(corpus_dir("main"), &c);
  ASSERT_TRUE(e.ok()) << e.to_string();
  const CorpusManifest& m = c.manifest();
  EXPECT_EQ(m.image_format, "jpg");
  EXPECT_EQ(m.views[0].width_px, 320u);
  EXPECT_EQ(m.language, "en");
  ASSERT_EQ(c.utterances().size(), 2u);
  const Utterance& u = c.utterances()[1];
  EXPECT_EQ(u.first_frame, c.utterances()[0].last_frame + 1);
  EXPECT_EQ(u.last_frame + 1, c.frame_count());
  // Two built-in sentences of a few seconds each.
  EXPECT_GT(u.duration_s(m.frame_rate_hz), 1.5);
  std::vector<TimedPhoneme> phones;
  ASSERT_TRUE(c.load_alignment(u, &phones).ok());
  ASSERT_GT(phones.size(), 10u);
  EXPECT_EQ(phones.front().symbol, "sil");
  EXPECT_NEAR(phones.back().end_s, u.duration_s(m.frame_rate_hz), 1e-6);
  cv::Mat img;
  ASSERT_TRUE(c.load_image(c.frame_count() - 1, 1, &img).ok());
  FrameLandmarks lm;
  ASSERT_TRUE(c.load_landmarks(0, 1, &lm).ok());
  std::vector<NovelView> novel;
  ASSERT_TRUE(c.load_novel_views(&novel).ok());
  ASSERT_EQ(novel.size(), 3u);
  EXPECT_EQ(novel[2].camera.yaw_deg, 60.0);
  EXPECT_EQ(novel[0].utterance_id, u.id);
  ASSERT_TRUE(fs::exists(c.novel_image_path(novel[1], u.first_frame)));
  EXPECT_EQ(c.chessboard_pairs().size(), 6u);
}

void projected_truth_agrees_with_the_landmarks(const char* which) {
  {
    Corpus c;
    ASSERT_TRUE(Corpus::open(corpus_dir(which), &c).ok());
    std::array<TruthCamera, 2> cams;
    ASSERT_TRUE(c.load_truth_cameras(&cams).ok());
    std::vector<TruthFrame> truth;
    ASSERT_TRUE(c.load_truth_frames(&truth).ok());
    double sum2 = 0, worst = 0;
    size_t n = 0, hidden_view1 = 0, hidden_view0 = 0, hidden_near_side = 0, hidden_far_outer = 0;
    for (uint32_t f = 0; f < c.frame_count(); ++f)
      for (uint32_t v = 0; v < 2; ++v) {
        FrameLandmarks lm;
        ASSERT_TRUE(c.load_landmarks(f, v, &lm).ok());
        for (size_t k = 0; k < 68; ++k) {
          if (!lm.points[k].visible) {
            ++(v ? hidden_view1 : hidden_view0);
            // View 1 looks from the subject's left (image right in view 0): the near-side jaw,
            // brow and eye (9-16, 22-26, 42-47) stay visible, the far outer jaw/brow (0, 17) not.
            if (v == 1 && ((k >= 9 && k <= 16) || (k >= 22 && k <= 26) || (k >= 42 && k <= 47))) ++hidden_near_side;
            if (v == 1 && (k == 0 || k == 17)) ++hidden_far_outer;
          }
          if (v == 1 && k < 17) continue;   // the truth holds view 0's jaw outline
          const cv::Point2d p = project(cams[v], truth[f], truth[f].landmarks_m[k]);
          const double dx = lm.points[k].x_px - p.x, dy = lm.points[k].y_px - p.y;
          sum2 += dx * dx + dy * dy;
          worst = std::max(worst, std::max(std::abs(dx), std::abs(dy)));
          n += 2;
        }
      }
    const double rms = std::sqrt(sum2 / static_cast<double>(n));
    if (std::string(which) == "exact") {
      EXPECT_LT(worst, 0.002) << which;   // only the 3-decimal rounding of the .pts files
    } else {
      EXPECT_NEAR(rms, 0.7, 0.07) << which;   // sigma of the default noise, over thousands of values
    }
    // The half-profile view hides part of the far side of the face; the frontal view hides little.
    EXPECT_GT(hidden_view1, c.frame_count() * 2) << which;
    EXPECT_LT(hidden_view0, hidden_view1 / 4 + 1) << which;
    EXPECT_EQ(hidden_near_side, 0u) << which;
    EXPECT_GT(hidden_far_outer, c.frame_count()) << which;
  }
}

void calibration_matches_the_true_cameras() {
  Corpus c;
  ASSERT_TRUE(Corpus::open(corpus_dir("main"), &c).ok());
  StereoCalibration cal;
  ASSERT_TRUE(c.load_calibration(&cal).ok());
  std::array<TruthCamera, 2> cams;
  ASSERT_TRUE(c.load_truth_cameras(&cams).ok());
  const cv::Matx33d R0(cams[0].camera.R.data()), R1(cams[1].camera.R.data());
  const cv::Vec3d t0(cams[0].camera.t.data()), t1(cams[1].camera.t.data());
  const cv::Matx33d R = R1 * R0.t();
  const cv::Vec3d T = t1 - R * t0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cal.T.at<double>(i, 0), T[i], 1e-12);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(cal.R.at<double>(i, j), R(i, j), 1e-12);
  }
  // A 45 degree rotation about the vertical axis.
  EXPECT_NEAR(std::acos((cv::trace(R) - 1) / 2) * 180 / M_PI, 45.0, 1e-9);
  // OpenCV pixel convention in calibration.yml, Facet's in truth/.
  EXPECT_NEAR(cal.K1.at<double>(0, 2), cams[0].camera.cx_px - 0.5, 1e-12);
  EXPECT_NEAR(cal.K2.at<double>(1, 1), cams[1].camera.fy_px, 1e-12);
}

void chessboards_reproject_with_the_true_calibration() {
  Corpus c;
  ASSERT_TRUE(Corpus::open(corpus_dir("main"), &c).ok());
  const ChessboardSpec& spec = c.manifest().chessboard;
  const cv::Size pattern(static_cast<int>(spec.inner_cols), static_cast<int>(spec.inner_rows));
  StereoCalibration cal;
  ASSERT_TRUE(c.load_calibration(&cal).ok());
  std::vector<cv::Point3f> board;
  for (int r = 0; r < pattern.height; ++r)
    for (int col = 0; col < pattern.width; ++col)
      board.emplace_back(static_cast<float>(col * spec.square_m), static_cast<float>(r * spec.square_m), 0.0f);
  int found_pairs = 0;
  for (const ChessboardPair& pair : c.chessboard_pairs()) {
    std::vector<cv::Point2f> corners[2];
    bool ok = true;
    for (int v = 0; v < 2; ++v) {
      const cv::Mat img = cv::imread(c.path(v ? pair.view1_path : pair.view0_path), cv::IMREAD_GRAYSCALE);
      ok = ok && cv::findChessboardCorners(img, pattern, corners[v]);
      if (ok) cv::cornerSubPix(img, corners[v], cv::Size(5, 5), cv::Size(-1, -1),
                               cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
    }
    if (!ok) continue;
    ++found_pairs;
    // The board pose from view 0, carried to view 1 by the stereo calibration, lands on view 1's corners.
    cv::Mat rvec, tvec;
    ASSERT_TRUE(cv::solvePnP(board, corners[0], cal.K1, cal.D1, rvec, tvec));
    cv::Mat R0;
    cv::Rodrigues(rvec, R0);
    const cv::Mat R1 = cal.R * R0, t1 = cal.R * tvec + cal.T;
    cv::Mat rvec1;
    cv::Rodrigues(R1, rvec1);
    std::vector<cv::Point2f> projected;
    cv::projectPoints(board, rvec1, t1, cal.K2, cal.D2, projected);
    double err2 = 0;
    for (size_t i = 0; i < projected.size(); ++i) {
      const cv::Point2f d = projected[i] - corners[1][i];
      err2 += d.dot(d);
    }
    EXPECT_LT(std::sqrt(err2 / static_cast<double>(projected.size())), 0.5) << pair.view0_path;
  }
  EXPECT_GE(found_pairs, 4);
}

void landmarks_lie_on_the_rendered_features() {
  Corpus c;
  ASSERT_TRUE(Corpus::open(corpus_dir("exact"), &c).ok());
  std::vector<TruthFrame> truth;
  ASSERT_TRUE(c.load_truth_frames(&truth).ok());
  // The frame with the widest-open mouth.
  uint32_t f = 0;
  for (uint32_t i = 0; i < truth.size(); ++i)
    if (truth[i].articulation.jaw_open > truth[f].articulation.jaw_open) f = i;
  ASSERT_GT(truth[f].articulation.jaw_open, 0.4f);
  cv::Mat img;
  ASSERT_TRUE(c.load_image(f, 0, &img).ok());
  FrameLandmarks lm;
  ASSERT_TRUE(c.load_landmarks(f, 0, &lm).ok());
  auto mid = [&](int a, int b) {
    return cv::Point(static_cast<int>((lm.points[a].x_px + lm.points[b].x_px) / 2),
                     static_cast<int>((lm.points[a].y_px + lm.points[b].y_px) / 2));
  };
  auto redness = [&](cv::Point p) {
    const cv::Vec3b bgr = img.at<cv::Vec3b>(p);
    return (bgr[2] + 1.0) / (bgr[1] + 1.0);
  };
  auto luma = [&](cv::Point p) {
    const cv::Vec3b bgr = img.at<cv::Vec3b>(p);
    return 0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2];
  };
  // Between the outer and the inner lip contour: lip colour, redder than the cheek.
  const double cheek = redness(mid(31, 3));
  for (auto [outer, inner] : {std::pair{50, 61}, {52, 63}, {56, 65}, {58, 67}})
    EXPECT_GT(redness(mid(outer, inner)), cheek + 0.12) << outer << "-" << inner;
  // Between the inner contours of the open mouth: darker than the lips (cavity, tongue or teeth in
  // shadow are all darker than the lit lips here).
  EXPECT_LT(luma(mid(62, 66)), luma(mid(51, 62)));
  // Eye corners are darker/different from the skin beside them is too fragile; the nose tip is on
  // skin, inside the face, so it is not the backdrop colour at the image corner.
  const cv::Vec3b corner = img.at<cv::Vec3b>(2, 2);
  const cv::Point nose(static_cast<int>(lm.points[30].x_px), static_cast<int>(lm.points[30].y_px));
  EXPECT_GT(cv::norm(cv::Vec3d(img.at<cv::Vec3b>(nose)) - cv::Vec3d(corner)), 40.0);
}

// One test per corpus, so that each is written once (ctest runs every test in its own process).
TEST(SynthCorpus, TwoSentencesWithEveryPart) {
  checker_accepts("main");
  reader_reads_it_back();
  projected_truth_agrees_with_the_landmarks("main");
  calibration_matches_the_true_cameras();
  chessboards_reproject_with_the_true_calibration();
  remove_corpus("main");
}

// Each view's clean plate is the set without the subject: on lossless frames, the same pixels
// wherever the subject is not (the corners), and a head-sized part of the frame differs.
void plates_are_the_set_without_the_subject() {
  Corpus c;
  ASSERT_TRUE(Corpus::open(corpus_dir("exact"), &c).ok());
  for (uint32_t v = 0; v < 2; ++v) {
    ASSERT_TRUE(c.has_plate(v)) << v;
    cv::Mat plate, img;
    ASSERT_TRUE(c.load_plate(v, &plate).ok()) << v;
    ASSERT_TRUE(c.load_image(0, v, &img).ok()) << v;
    ASSERT_EQ(plate.size(), img.size());
    for (const cv::Rect r : {cv::Rect(0, 0, 12, 12), cv::Rect(img.cols - 12, 0, 12, 12)}) {
      cv::Mat d;
      cv::absdiff(plate(r), img(r), d);
      EXPECT_EQ(cv::countNonZero(d.reshape(1)), 0) << "view " << v;
    }
    cv::Mat d, grey;
    cv::absdiff(plate, img, d);
    cv::cvtColor(d, grey, cv::COLOR_BGR2GRAY);
    const double share = static_cast<double>(cv::countNonZero(grey > 16)) / static_cast<double>(grey.total());
    EXPECT_GT(share, 0.05) << "view " << v;
    EXPECT_LT(share, 0.6) << "view " << v;
  }
  EXPECT_FALSE(c.has_plate(2));
  cv::Mat none;
  EXPECT_EQ(c.load_plate(2, &none).code, format::ErrorCode::kIndexOutOfRange);
}

TEST(SynthCorpus, ExactLandmarksOnLosslessFrames) {
  checker_accepts("exact");
  projected_truth_agrees_with_the_landmarks("exact");
  landmarks_lie_on_the_rendered_features();
  plates_are_the_set_without_the_subject();
  remove_corpus("exact");
}

TEST(SynthCorpus, Mandarin) {
  checker_accepts("mandarin");
  remove_corpus("mandarin");
}

std::map<std::string, std::string> read_tree(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    files[fs::relative(e.path(), dir).string()] = s.str();
  }
  return files;
}

TEST(SynthDeterminism, SameOptionsSameBytesWhateverTheThreads) {
  SynthOptions o;
  o.texts = {"Hi there."};
  o.sentences = 1;
  o.width_px = 160;
  o.height_px = 120;
  o.novel_view_utterances = 1;
  o.novel_yaws_deg = {30.0};
  o.chessboard_poses = 2;
  o.seed = 11;
  o.out_dir = temp_dir("det1");
  o.threads = 1;
  ASSERT_TRUE(synthesize_corpus(o).ok());
  o.out_dir = temp_dir("det3");
  o.threads = 3;
  ASSERT_TRUE(synthesize_corpus(o).ok());
  const auto a = read_tree(temp_dir("det1")), b = read_tree(temp_dir("det3"));
  EXPECT_GT(a.size(), 50u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    auto it = b.find(name);
    ASSERT_NE(it, b.end()) << name;
    EXPECT_TRUE(it->second == bytes) << name << " differs";
  }
  // Another seed: another subject (different frames).
  o.out_dir = temp_dir("det_seed");
  o.seed = 12;
  o.novel_view_utterances = 0;
  o.chessboard_poses = 0;
  ASSERT_TRUE(synthesize_corpus(o).ok());
  const auto c = read_tree(temp_dir("det_seed"));
  EXPECT_NE(c.at("frames/view0/000005.jpg"), a.at("frames/view0/000005.jpg"));
  for (const char* d : {"det1", "det3", "det_seed"}) fs::remove_all(temp_dir(d));
}

TEST(SynthOptionsCheck, BadOptionsAreRejected) {
  SynthOptions o;
  o.out_dir = temp_dir("bad");
  auto rejected = [](SynthOptions x) { return synthesize_corpus(x).code == format::ErrorCode::kInvalidArgument; };
  SynthOptions x = o;
  x.language = "fr";
  EXPECT_TRUE(rejected(x));
  x = o;
  x.sentences = 0;
  EXPECT_TRUE(rejected(x));
  x = o;
  x.width_px = 10;
  EXPECT_TRUE(rejected(x));
  x = o;
  x.image_format = "bmp";
  EXPECT_TRUE(rejected(x));
  x = o;
  x.novel_yaws_deg = {15.0, 15.2};
  EXPECT_TRUE(rejected(x));
  x = o;
  x.out_dir.clear();
  EXPECT_TRUE(rejected(x));
  EXPECT_FALSE(fs::exists(o.out_dir));
}

}  // namespace
}  // namespace facet::exporter
