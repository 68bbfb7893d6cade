// The export pipeline: the paper's sections 1-5 in order, each step a module of its own.
#include "facet/exporter/pipeline.h"

#include <unistd.h>

#include <algorithm>
#include <iterator>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "facet/exporter/calibration.h"
#include "facet/exporter/corpus.h"
#include "facet/exporter/layout.h"
#include "facet/exporter/mesh_topology.h"
#include "facet/exporter/normalization.h"
#include "facet/exporter/packing.h"
#include "facet/exporter/pdm.h"
#include "facet/exporter/phoneme_classes.h"
#include "facet/exporter/procrustes.h"
#include "facet/exporter/rigid_part.h"
#include "facet/exporter/shape_fit.h"
#include "facet/exporter/texture_fit.h"
#include "facet/exporter/texture_space.h"
#include "facet/exporter/trajectory_training.h"
#include "facet/exporter/triangulation.h"
#include "parallel_for.h"

namespace facet::exporter {
namespace {

using Clock = std::chrono::steady_clock;

// OpenCV's FileStorage calibrations index pixel centres at integers; Facet's pixels have their
// centres at +0.5 (asset.h). calibration.yml follows OpenCV (docs/corpus-format.md).
constexpr double kCalibrationYmlPixelShift = kOpenCvPixelShift;

const cv::Matx33d kGltfFromCv(1, 0, 0, 0, -1, 0, 0, 0, -1);

// A phoneme symbol with at least this many training frames gets a trajectory class of its own
// (docs/exporter-decisions.md): about a second of speech, enough for a stable mean and variance
// of every parameter.
constexpr uint32_t kMinSymbolFrames = 25;
// The dominance model's prior strengths tried on the validation split (multiples of
// DominanceOptions' priors), and the iterations of the final fit that starts from the best.
constexpr double kDominancePriorStrengths[] = {0.5, 1.0, 2.0};
// The texture by shape's grid (docs/exporter-decisions.md): neighbours averaged, and the weight of
// the planned texture (0: the neighbours' alone).
constexpr int kShapeTextureNeighbours[] = {4, 8, 16, 32};
constexpr double kShapeTextureBlends[] = {0.0, 0.15, 0.3, 0.5, 0.7};
constexpr int kDominanceFinalIterations = 8;

ViewLandmarks to_view_landmarks(const FrameLandmarks& f) {
  ViewLandmarks lm;
  if (f.points.size() != static_cast<size_t>(kLandmarkCount)) return lm;
  lm.present = true;
  for (size_t i = 0; i < f.points.size(); ++i) {
    lm.points[i] = {f.points[i].x_px, f.points[i].y_px};
    lm.visible[i] = f.points[i].visible ? 1 : 0;
  }
  return lm;
}

StereoRig rig_from_corpus(const StereoCalibration& c, double shift) {
  StereoRig r;
  auto intr = [shift](const cv::Mat& K, const cv::Mat& D, cv::Size size) {
    Intrinsics in;
    in.width_px = size.width;
    in.height_px = size.height;
    in.fx_px = K.at<double>(0, 0);
    in.fy_px = K.at<double>(1, 1);
    in.cx_px = K.at<double>(0, 2) + shift;
    in.cy_px = K.at<double>(1, 2) + shift;
    cv::Mat d = D.reshape(1, 1);
    for (int i = 0; i < 5 && i < d.cols; ++i) in.distortion[static_cast<size_t>(i)] = d.at<double>(0, i);
    return in;
  };
  r.views[0] = intr(c.K1, c.D1, c.image_size1);
  r.views[1] = intr(c.K2, c.D2, c.image_size2);
  r.R = cv::Matx33d(c.R.ptr<double>());
  r.T = cv::Vec3d(c.T.ptr<double>());
  r.rms_px = c.rms_px;
  return r;
}

// The pull of a refined prototype towards its image of the previous round (the recorded frame at
// first), relative to the mean weight mass per prototype, so that a rarely blended prototype
// stays near its recorded frame.
constexpr double kPrototypePull = 1e-3;
// Refinement stops when a round lowered the training frames' texture RMS median by less than this.
constexpr double kPrototypeMinGain = 0.01;

cv::Mat subsample(const cv::Mat& img, int step) {
  if (step <= 1) return img;
  cv::Mat out((img.rows + step - 1) / step, (img.cols + step - 1) / step, img.type());
  const size_t px = img.elemSize();
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x)
      std::memcpy(out.ptr(y, x), img.ptr(y * step, x * step), px);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// Per-frame fitting result.
struct FrameParams {
  bool fitted = false;
  bool texture_only = false;
  ShapeFit shape;
  Eigen::VectorXd t;
  double texture_rms = 0;
};

cv::Matx33d euler_yxz(double yaw, double pitch, double roll) {
  cv::Matx33d Ry, Rx, Rz;
  cv::Rodrigues(cv::Vec3d(0, yaw, 0), Ry);
  cv::Rodrigues(cv::Vec3d(pitch, 0, 0), Rx);
  cv::Rodrigues(cv::Vec3d(0, 0, roll), Rz);
  return Ry * Rx * Rz;
}

class Exporter {
 public:
  Exporter(const ExportOptions& o, ExportReport* r) : opt_(o), rep_(r) {}
  Status run();

 private:
  void say(const std::string& line) const {
    if (opt_.progress) opt_.progress(line);
  }
  Status timed(const std::string& step, const std::function<Status()>& fn);
  Status step_open();
  Status step_calibration();
  Status step_landmarks();
  Status step_texture_space();
  Status step_pdm();
  Status refine_vertex_depths();
  Status step_layouts();
  Status step_fitting();
  void build_texture_basis();
  Status refine_prototypes(std::vector<FrameParams>* results, const std::vector<std::vector<uint8_t>>& cache);
  Status solve_texture(const std::array<cv::Mat, 2>& images, const ShapeFit& shape, const Eigen::VectorXd& start,
                       FrameParams* out) const;
  Status warp_texels(uint32_t frame, const ShapeFit& shape, std::vector<uint8_t>* x) const;
  void solve_texels(const std::vector<uint8_t>& x, const Eigen::VectorXd& start, FrameParams* out) const;
  Status step_trajectory();
  Status step_rigid_and_pack();
  Status step_truth();
  void make_figures();

  Status load_image(uint32_t frame, int view, cv::Mat* img) const {
    const format::Error e = corpus_.load_image(frame, static_cast<uint32_t>(view), img);
    if (!e.ok()) return Status::error("corpus", e.to_string(), frame);
    return Status::success();
  }
  std::vector<cv::Point2d> shape_in_view(const Shape3D& s, int view) const;

  const ExportOptions& opt_;
  ExportReport* rep_;
  Corpus corpus_;
  StereoRig rig_;
  std::array<ModelCamera, 2> cams_;
  cv::Vec3d head_centre_{0, 0, 0};
  std::vector<std::array<ViewLandmarks, 2>> lm_;   // per corpus frame
  std::vector<uint32_t> train_frames_, fit_frames_;
  std::vector<uint8_t> held_out_;                  // per corpus frame
  std::vector<size_t> train_utts_, held_utts_;
  uint32_t reference_frame_ = 0;
  double epipolar_gate_px_ = kEpipolarGatePx;   // the stereo gate, widened for noisy landmarks
  FaceMasks masks_;
  std::vector<uint32_t> proto_frames_;
  std::vector<Shape3D> proto_shapes_;              // view-1 camera space
  MeshTopology topo_;
  PointDistributionModel pdm_;
  std::array<cv::Vec3d, kLandmarkCount> rigid_model_{};
  std::array<cv::Vec3d, kLandmarkCount> reference_model_{};
  TrainedSubject subject_;
  cv::Mat silhouette_;              // head_shell: the subject in the frontal reference frame
  std::array<cv::Mat, 2> plates_;   // head_shell: the clean plates of both views
  std::unique_ptr<ShapeFitter> fitter_;
  TextureBasis basis_;
  std::array<std::vector<int>, 2> texel_;          // byte offsets of the masked layout texels per view
  std::map<uint32_t, FrameParams> params_;         // per fitted frame
  std::vector<TrajectoryUtterance> traj_utts_;     // per utterance (corpus order)
};

Status Exporter::timed(const std::string& step, const std::function<Status()>& fn) {
  const auto t0 = Clock::now();
  say("[" + step + "] ...");
  Status st;
  try {
    st = fn();
  } catch (const cv::Exception& e) {
    st = Status::error(step, std::string("OpenCV: ") + e.what());
  } catch (const std::exception& e) {
    st = Status::error(step, e.what());
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  rep_->times.push_back({step, s});
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%s] %.2f s, peak memory %.0f MB", step.c_str(), s, peak_rss_kb() / 1024.0);
  say(buf);
  if (!st.ok() && st.step.empty()) st.step = step;
  return st;
}

Status Exporter::run() {
  const auto t0 = Clock::now();
  rep_->corpus = opt_.corpus_dir;
  rep_->output = opt_.output_path;
  Status st;
  if (!(st = timed("corpus", [&] { return step_open(); })).ok()) return st;
  if (!(st = timed("calibration", [&] { return step_calibration(); })).ok()) return st;
  if (!(st = timed("landmarks", [&] { return step_landmarks(); })).ok()) return st;
  if (!(st = timed("texture_space", [&] { return step_texture_space(); })).ok()) return st;
  if (!(st = timed("pdm", [&] { return step_pdm(); })).ok()) return st;
  if (!(st = timed("layout", [&] { return step_layouts(); })).ok()) return st;
  if (!(st = timed("fitting", [&] { return step_fitting(); })).ok()) return st;
  if (!(st = timed("trajectory", [&] { return step_trajectory(); })).ok()) return st;
  if (!(st = timed("packing", [&] { return step_rigid_and_pack(); })).ok()) return st;
  if (corpus_.has_truth())
    if (!(st = timed("truth", [&] { return step_truth(); })).ok()) return st;
  rep_->total_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  rep_->peak_rss_kb = peak_rss_kb();
  if (!opt_.report_dir.empty()) {
    make_figures();
    st = write_report(opt_.report_dir, *rep_);
    if (!st.ok()) return st;
    say("report written to " + opt_.report_dir);
  }
  return Status::success();
}

// --- corpus ------------------------------------------------------------------------------------

Status Exporter::step_open() {
  if (opt_.check_corpus) {
    std::vector<CorpusProblem> problems;
    CheckOptions co;
    co.decode_images = false;   // sizes from the headers; every frame is decoded later anyway
    const int rc = check_corpus(opt_.corpus_dir, co, &problems);
    if (rc != 0) {
      std::string msg = "the corpus fails the corpus check (" + std::to_string(problems.size()) + " problems):";
      for (size_t i = 0; i < problems.size() && i < 25; ++i) msg += "\n  " + problems[i].to_string();
      if (problems.size() > 25) msg += "\n  ...";
      return Status::error("corpus", msg);
    }
  }
  const format::Error e = Corpus::open(opt_.corpus_dir, &corpus_);
  if (!e.ok()) return Status::error("corpus", e.to_string());
  if (corpus_.view_count() != 2) return Status::error("corpus", "the corpus must have exactly 2 views");
  if (opt_.head_shell)
    for (uint32_t v = 0; v < 2; ++v)
      if (!corpus_.has_plate(v))
        return Status::error("options", "--head-shell needs a clean plate of both views (the set without the subject); "
                                       "the corpus has no " + corpus_.plate_path(v));
  rep_->frame_count = corpus_.frame_count();
  rep_->utterances = static_cast<uint32_t>(corpus_.utterances().size());
  say("  " + std::to_string(corpus_.frame_count()) + " frame pairs, " +
      std::to_string(corpus_.utterances().size()) + " utterances, language " + corpus_.manifest().language);
  return Status::success();
}

// --- step 1: calibration (section 1.1) ----------------------------------------------------------

Status Exporter::step_calibration() {
  const CorpusManifest& m = corpus_.manifest();
  const std::vector<ChessboardPair> pairs = corpus_.chessboard_pairs();
  StereoRig from_boards;
  bool have_boards = false;
  if (!pairs.empty() && m.chessboard.inner_cols > 1) {
    std::vector<cv::Mat> v1, v2;
    for (const ChessboardPair& p : pairs) {
      v1.push_back(cv::imread(corpus_.path(p.view0_path), cv::IMREAD_GRAYSCALE));
      v2.push_back(cv::imread(corpus_.path(p.view1_path), cv::IMREAD_GRAYSCALE));
      if (v1.back().empty() || v2.back().empty())
        return Status::error("calibration", "cannot read chessboard pair " + p.view0_path + " / " + p.view1_path);
    }
    const ChessboardPattern pat{static_cast<int>(m.chessboard.inner_cols), static_cast<int>(m.chessboard.inner_rows),
                                m.chessboard.square_m};
    Status st = calibrate_stereo(v1, v2, pat, &from_boards);
    if (!st.ok() && m.calibration_file.empty()) return st;
    if (st.ok()) {
      have_boards = true;
      rep_->chessboard_rms_px = from_boards.rms_px;
      rep_->chessboard_pairs = from_boards.pair_count;
      say("  chessboards: " + std::to_string(from_boards.pair_count) + " pairs, stereo RMS " +
          cv::format("%.3f px", from_boards.rms_px));
    } else {
      rep_->warnings.push_back("chessboard calibration failed (" + st.message + "); using " + m.calibration_file);
    }
  }
  if (!m.calibration_file.empty()) {
    StereoCalibration c;
    const format::Error e = corpus_.load_calibration(&c);
    if (!e.ok()) return Status::error("calibration", e.to_string());
    rig_ = rig_from_corpus(c, kCalibrationYmlPixelShift);
    rep_->calibration_source = m.calibration_file;
    rep_->calibration_rms_px = c.rms_px >= 0 ? c.rms_px : (have_boards ? from_boards.rms_px : -1);
  } else if (have_boards) {
    rig_ = from_boards;
    rep_->calibration_source = "chessboard";
    rep_->calibration_rms_px = from_boards.rms_px;
  } else {
    return Status::error("calibration", "the corpus has neither calibration.yml nor chessboard pairs");
  }
  const std::string bp = baseline_problem(cv::norm(rig_.T));
  if (!bp.empty()) return Status::error("calibration", rep_->calibration_source + ": " + bp);
  // Both a file and boards: their baselines must agree (a file in other units than the boards'
  // square, or of another rig, shows here first).
  if (have_boards && !m.calibration_file.empty()) {
    const double file_m = cv::norm(rig_.T), boards_m = cv::norm(from_boards.T);
    if (file_m > 1.5 * boards_m || boards_m > 1.5 * file_m)
      rep_->warnings.push_back(cv::format("%s gives a baseline of %.4g m, the chessboards %.4g m: the two do not "
                                          "describe one rig in one unit (the file is used)",
                                          m.calibration_file.c_str(), file_m, boards_m));
  }
  return Status::success();
}

// --- landmarks, frame sets and the reference frame (section 1.2, 2) -----------------------------

Status Exporter::step_landmarks() {
  const uint32_t F = corpus_.frame_count();
  lm_.assign(F, {});
  held_out_.assign(F, 0);
  const auto& utts = corpus_.utterances();
  if (opt_.hold_out < 0 || static_cast<size_t>(opt_.hold_out) >= utts.size())
    return Status::error("landmarks", "--hold-out " + std::to_string(opt_.hold_out) + " leaves no training utterance (" +
                                          std::to_string(utts.size()) + " utterances)");
  const size_t n_train = utts.size() - static_cast<size_t>(opt_.hold_out);
  for (size_t u = 0; u < utts.size(); ++u) {
    (u < n_train ? train_utts_ : held_utts_).push_back(u);
    for (uint32_t f = utts[u].first_frame; f <= utts[u].last_frame && f < F; ++f) {
      fit_frames_.push_back(f);
      if (u < n_train) train_frames_.push_back(f);
      else held_out_[f] = 1;
    }
  }
  Status st = parallel_for(static_cast<long>(fit_frames_.size()), opt_.threads, "landmarks", [&](long i) {
    const uint32_t f = fit_frames_[static_cast<size_t>(i)];
    for (uint32_t v = 0; v < 2; ++v) {
      if (!corpus_.has_landmarks(f, v)) continue;
      FrameLandmarks fl;
      const format::Error e = corpus_.load_landmarks(f, v, &fl);
      if (!e.ok()) return Status::error("landmarks", e.to_string(), f);
      lm_[f][v] = to_view_landmarks(fl);
    }
    return Status::success();
  });
  if (!st.ok()) return st;
  // Landmarks whose half-profile annotation is, over the corpus, no stereo correspondence of the
  // frontal one (median epipolar distance above the gate: contour points annotated on that view's
  // silhouette) are not used in view 2 at all, neither for the PDM nor for the fit.
  // The face contour (iBUG 0-16) is by definition the outline of the face in the image, not a
  // fixed surface point: a half-profile annotation puts it on that view's silhouette. Only the
  // chin tip (8), on the symmetry plane, can be the same point in both views; the epipolar test
  // below decides for it like for every other landmark.
  // The gate scales with the landmarks' noise: the median over the landmarks of their median
  // epipolar distance is that of a true correspondence, and the gate is 3 standard deviations of
  // it (never below kEpipolarGatePx), so that noisier landmarks than the synthetic subject's are
  // not all taken for non-correspondences (docs/exporter-decisions.md).
  {
    std::vector<int> excluded;
    for (int id = 0; id <= 16; ++id)
      if (id != 8) excluded.push_back(id);
    std::vector<const std::array<ViewLandmarks, 2>*> frames;
    for (uint32_t f : train_frames_) frames.push_back(&lm_[f]);
    const std::vector<std::pair<int, double>> medians = landmark_epipolar_medians(rig_, frames);
    rep_->epipolar_median_px = typical_epipolar_distance_px(medians);
    epipolar_gate_px_ = epipolar_gate_for_noise(rep_->epipolar_median_px);   // -1 (none measured): the fixed gate
    rep_->epipolar_gate_px = epipolar_gate_px_;
    rep_->landmark_noise_px = landmark_noise_px(rep_->epipolar_median_px);
    for (const auto& e : medians)
      if (e.second > epipolar_gate_px_) excluded.push_back(e.first);
    std::sort(excluded.begin(), excluded.end());
    if (epipolar_gate_px_ > kEpipolarGatePx)
      say(cv::format("  landmark epipolar distance median %.2f px: the stereo gate is widened to %.1f px",
                     rep_->epipolar_median_px, epipolar_gate_px_));
    if (!excluded.empty()) {
      std::string ids;
      for (int id : excluded) {
        ids += (ids.empty() ? "" : " ") + std::to_string(id);
        for (auto& l : lm_) l[1].visible[static_cast<size_t>(id)] = 0;
      }
      rep_->view2_excluded_landmarks = excluded;
      rep_->warnings.push_back("half-profile landmarks " + ids +
                               " are not used in view 2 (face-contour points, or median epipolar distance > " +
                               cv::format("%.1f", epipolar_gate_px_) + " px from the frontal point's epipolar line)");
      say("  half-profile landmarks without stereo correspondence (not used in view 2): " + ids);
    }
  }
  rep_->training_frames = static_cast<uint32_t>(train_frames_.size());
  rep_->held_out_frames = static_cast<uint32_t>(fit_frames_.size() - train_frames_.size());
  rep_->held_out_utterances = static_cast<uint32_t>(held_utts_.size());
  for (int v = 0; v < 2; ++v) {
    const bool any = std::any_of(train_frames_.begin(), train_frames_.end(),
                                 [&](uint32_t f) { return lm_[f][static_cast<size_t>(v)].present; });
    if (!any)
      return Status::error("landmarks", std::string("landmarks are missing in every training frame of view ") +
                                            (v == 0 ? "0 (frontal)" : "1 (half-profile)"));
  }
  // Reference frame I_1 (section 2: "a reference image which has no expressions or motion"):
  // the closed, neutral mouth — smallest inner-lip gap plus distance of the mouth width from the
  // median width, both relative to the eye-corner distance.
  std::vector<double> widths;
  for (uint32_t f : train_frames_) {
    const ViewLandmarks& a = lm_[f][0];
    if (a.present && lm_[f][1].present) widths.push_back(cv::norm(a.points[48] - a.points[54]) / std::max(1.0, cv::norm(a.points[36] - a.points[45])));
  }
  if (widths.empty()) return Status::error("landmarks", "no training frame has landmarks in both views");
  const double med_w = median(widths);
  double best = 1e30;
  bool found = false;
  for (uint32_t f : train_frames_) {
    const ViewLandmarks& a = lm_[f][0];
    if (!a.present || !lm_[f][1].present) continue;
    // The normalization landmarks and the mouth corners must be seen; the inner lip points of a
    // closed mouth are often marked occluded, so their annotated positions are used as they are.
    bool ok = true;
    for (int id : kNormalizationLandmarks) ok &= a.visible[static_cast<size_t>(id)] != 0;
    ok &= a.visible[48] != 0 && a.visible[54] != 0;
    if (!ok) continue;
    const double iod = std::max(1.0, cv::norm(a.points[36] - a.points[45]));
    const double gap = (cv::norm(a.points[61] - a.points[67]) + cv::norm(a.points[62] - a.points[66]) +
                        cv::norm(a.points[63] - a.points[65])) / (3 * iod);
    const double width = cv::norm(a.points[48] - a.points[54]) / iod;
    const double score = gap + std::abs(width - med_w);
    if (score < best - 1e-12) {
      best = score;
      reference_frame_ = f;
      found = true;
    }
  }
  if (!found) return Status::error("landmarks", "no training frame shows the mouth and eye corners in the frontal view");
  rep_->reference_frame = reference_frame_;
  // The scale of the face, in the calibration's units, before the steps that cost: a person's
  // outer eye corners (landmarks 36 and 45) lie about 9 cm apart. Far from that, the calibration
  // is not in metres (a board square or a T in millimetres), and every later step would silently
  // build a giant or a dwarf.
  {
    Shape3D ref;
    const Status ts = triangulate_landmarks(rig_, lm_[reference_frame_][0], lm_[reference_frame_][1], &ref, epipolar_gate_px_);
    if (!ts.ok()) return ts;
    if (ref.source[36] == PointSource::kTriangulated && ref.source[45] == PointSource::kTriangulated) {
      const double eyes_m = cv::norm(ref.points[36] - ref.points[45]);
      rep_->outer_eye_distance_m = eyes_m;
      if (!(eyes_m >= kMinEyeDistance_m && eyes_m <= kMaxEyeDistance_m))
        return Status::error("landmarks", cv::format("the reference face's outer eye corners are %.4g m apart (a person's "
                                                     "are about 0.09 m): the calibration (%s) is not in metres",
                                                     eyes_m, rep_->calibration_source.c_str()),
                             reference_frame_);
    }
  }
  topo_ = mouth_mesh_topology(lm_[reference_frame_][0]);
  say("  reference frame " + std::to_string(reference_frame_) + ", " + std::to_string(train_frames_.size()) +
      " training frames, " + std::to_string(rep_->held_out_frames) + " held out");
  return Status::success();
}

// --- steps 2-3: normalization and texture space (sections 1.2, 2.1) ------------------------------

Status Exporter::step_texture_space() {
  const ViewLandmarks& ref = lm_[reference_frame_][0];
  const cv::Size image_size(static_cast<int>(corpus_.manifest().views[0].width_px),
                            static_cast<int>(corpus_.manifest().views[0].height_px));
  masks_ = make_face_masks(ref, image_size, default_landmark_set());
  const NormalizedSampler sampler(masks_.mouth_box, opt_.texture_grid);
  const cv::Mat gmask = sampler.grid_mask(masks_.non_rigid);
  std::vector<int> idx;   // masked channel values of the grid sample
  for (int y = 0; y < gmask.rows; ++y)
    for (int x = 0; x < gmask.cols; ++x)
      if (gmask.at<uint8_t>(y, x))
        for (int c = 0; c < 3; ++c) idx.push_back((y * gmask.cols + x) * 3 + c);
  const int dim = static_cast<int>(idx.size());
  if (dim < 30) return Status::error("texture_space", "the non-rigid mask is nearly empty (check the reference landmarks)");
  rep_->texture_dimension = dim;
  // Fallback landmarks of the normalization: brows, nose and eyes (rigid, not on the contour).
  std::vector<int> stable_rigid;
  for (int id = 17; id < 48; ++id) stable_rigid.push_back(id);
  StreamingPca pca(dim);
  const long n = static_cast<long>(train_frames_.size());
  constexpr long kChunk = 64;
  std::vector<std::vector<float>> slots(kChunk);
  long no_homography = 0;
  std::vector<uint8_t> slot_no_h(kChunk, 0);
  for (long begin = 0; begin < n; begin += kChunk) {
    const long count = std::min(kChunk, n - begin);
    Status st = parallel_for(count, opt_.threads, "texture_space", [&](long k) {
      const uint32_t f = train_frames_[static_cast<size_t>(begin + k)];
      cv::Mat img;
      Status s = load_image(f, 0, &img);
      if (!s.ok()) return s;
      cv::Matx33d H = cv::Matx33d::eye();
      slot_no_h[static_cast<size_t>(k)] = 0;
      if (f != reference_frame_ && !head_motion_homography(lm_[f][0], ref, &H).ok() &&
          !head_motion_homography_least_squares(lm_[f][0], ref, stable_rigid, &H).ok()) {
        H = cv::Matx33d::eye();
        slot_no_h[static_cast<size_t>(k)] = 1;
      }
      const cv::Mat sample = sampler.sample(img, H);
      std::vector<float>& out = slots[static_cast<size_t>(k)];
      out.resize(static_cast<size_t>(dim));
      const uint8_t* p = sample.ptr<uint8_t>();
      for (int i = 0; i < dim; ++i) out[static_cast<size_t>(i)] = p[idx[static_cast<size_t>(i)]];
      return Status::success();
    });
    if (!st.ok()) return st;
    for (long k = 0; k < count; ++k) {
      st = pca.add(slots[static_cast<size_t>(k)].data());
      if (!st.ok()) return st;
      no_homography += slot_no_h[static_cast<size_t>(k)];
    }
  }
  if (no_homography > 0)
    rep_->warnings.push_back(std::to_string(no_homography) +
                             " frames had neither the 4 normalization landmarks nor 6 other rigid ones; sampled without head-motion normalization");
  PcaModel model;
  Status st = pca.finish(opt_.variance_kept, opt_.max_texture_components, &model);
  if (!st.ok()) return st;
  Eigen::MatrixXd coords;
  st = pca.project_all(model, &coords);
  if (!st.ok()) return st;
  rep_->texture_components = model.components();
  rep_->texture_cumulative = model.cumulative;
  const int ref_row = static_cast<int>(std::find(train_frames_.begin(), train_frames_.end(), reference_frame_) - train_frames_.begin());
  std::vector<uint8_t> eligible(train_frames_.size());
  for (size_t i = 0; i < train_frames_.size(); ++i) {
    const auto& l = lm_[train_frames_[i]];
    eligible[i] = l[0].present && l[1].present && l[0].visible_count() >= 40 && l[1].visible_count() >= 30;
  }
  std::vector<int> rows;
  const int hull = std::min(opt_.hull_prototypes, opt_.prototypes - 1);
  if (hull < opt_.hull_prototypes)
    say(cv::format("  %d hull prototypes instead of the %d asked: %d prototypes leave %d after the reference", hull,
                   opt_.hull_prototypes, opt_.prototypes, opt_.prototypes - 1));
  st = select_prototypes(coords, model.eigenvalues, ref_row, opt_.prototypes, opt_.seed, &rows, nullptr, &eligible, hull);
  if (!st.ok()) return st;
  proto_frames_.clear();
  for (int r : rows) proto_frames_.push_back(train_frames_[static_cast<size_t>(r)]);
  rep_->prototype_frames = proto_frames_;
  say(cv::format("  %d texture components keep %.1f %% of the variance (sample dimension %d); %d prototypes",
                 model.components(), 100.0 * model.cumulative[static_cast<size_t>(model.components() - 1)], dim,
                 static_cast<int>(proto_frames_.size())));
  return Status::success();
}

// --- step 4: 3-D PDM (section 2.2) ----------------------------------------------------------------

std::vector<cv::Point2d> Exporter::shape_in_view(const Shape3D& s, int view) const {
  const std::vector<cv::Vec3d> v = topo_.evaluate_3d(s.points);
  std::vector<cv::Point2d> px;
  for (const cv::Vec3d& X : v) {
    const cv::Vec3d Xc = view == 0 ? X : rig_.R * X + rig_.T;
    double uv[2];
    project_camera_point(rig_.views[static_cast<size_t>(view)], Xc.val, uv);
    px.emplace_back(uv[0], uv[1]);
  }
  return px;
}

// The depth of the added mesh vertices from both views (mesh_topology.h depth_groups). Their
// combinations of landmarks fix where they lie on the face in the frontal view but not how far
// the skin there lies behind the lips. Each group moves along d = nose base (33) - nose tip (30),
// which turns with the head, by the multiple of d (-0.5 ... 1.5 in steps of 1/8) whose triangles
// look the most alike in the two views: over the prototype frames, every view-1 pixel of a
// triangle on the group is compared with the view-2 pixel at the same point of the triangle
// (mean squared colour difference). Only triangles that both views see from the front at every
// candidate of a frame count. Two sweeps over the groups; deterministic (sums in frame order).
Status Exporter::refine_vertex_depths() {
  const auto& groups = topo_.depth_groups;
  if (groups.empty()) return Status::success();
  const size_t N = proto_frames_.size();
  std::vector<std::array<cv::Mat, 2>> images(N);
  Status st = parallel_for(static_cast<long>(2 * N), opt_.threads, "mesh_depth", [&](long k) {
    return load_image(proto_frames_[static_cast<size_t>(k / 2)], static_cast<int>(k % 2),
                      &images[static_cast<size_t>(k / 2)][static_cast<size_t>(k % 2)]);
  });
  if (!st.ok()) return st;
  std::vector<double> candidates;
  for (int i = -4; i <= 12; ++i) candidates.push_back(0.125 * i);
  std::vector<double> chosen(groups.size(), 0.0);
  const auto project = [this](const cv::Vec3d& X, int view) {
    const cv::Vec3d Xc = view == 0 ? X : rig_.R * X + rig_.T;
    double uv[2];
    project_camera_point(rig_.views[static_cast<size_t>(view)], Xc.val, uv);
    return cv::Point2d(uv[0], uv[1]);
  };
  // Mean error of the triangles on group g at each of the candidates, the other groups at their
  // multiples chosen so far.
  const auto group_costs = [&](size_t g, std::vector<double>* costs) -> Status {
    std::vector<size_t> tris;
    for (size_t t = 0; t < topo_.triangles.size(); ++t)
      for (uint32_t v : topo_.triangles[t])
        if (std::find(groups[g].begin(), groups[g].end(), v) != groups[g].end()) {
          tris.push_back(t);
          break;
        }
    const size_t C = candidates.size();
    std::vector<double> se(N * C, 0.0), px(N * C, 0.0);
    Status s = parallel_for(static_cast<long>(N), opt_.threads, "mesh_depth", [&](long pl) {
      const size_t p = static_cast<size_t>(pl);
      const Shape3D& shape = proto_shapes_[p];
      std::vector<cv::Vec3d> V = topo_.evaluate_3d(shape.points);
      const cv::Vec3d d = shape.points[33] - shape.points[30];
      for (size_t h = 0; h < groups.size(); ++h)
        for (uint32_t v : groups[h]) V[v] += chosen[h] * d;
      // Per candidate, the projections of the triangles' vertices; a triangle counts when it
      // faces both cameras (the frontal winding, area >= 4 px^2) at every candidate.
      std::vector<std::array<std::vector<cv::Point2d>, 2>> proj(C);
      for (size_t c = 0; c < C; ++c)
        for (int view = 0; view < 2; ++view) {
          auto& P = proj[c][static_cast<size_t>(view)];
          P.resize(V.size());
          for (size_t v = 0; v < V.size(); ++v) {
            const bool moved = std::find(groups[g].begin(), groups[g].end(), v) != groups[g].end();
            P[v] = project(moved ? V[v] + (candidates[c] - chosen[g]) * d : V[v], view);
          }
        }
      std::vector<size_t> ok;
      for (size_t t : tris) {
        bool good = true;
        const auto& T = topo_.triangles[t];
        for (size_t c = 0; c < C && good; ++c)
          for (int view = 0; view < 2 && good; ++view) {
            const auto& P = proj[c][static_cast<size_t>(view)];
            good = (P[T[1]] - P[T[0]]).cross(P[T[2]] - P[T[0]]) < -8.0;   // twice the area, frontal winding
          }
        if (good) ok.push_back(t);
      }
      for (size_t c = 0; c < C; ++c)
        for (size_t t : ok) {
          const auto& T = topo_.triangles[t];
          const auto& P0 = proj[c][0];
          const auto& P1 = proj[c][1];
          add_two_view_triangle_error(images[p][0], {P0[T[0]], P0[T[1]], P0[T[2]]}, images[p][1],
                                      {P1[T[0]], P1[T[1]], P1[T[2]]}, &se[p * C + c], &px[p * C + c]);
        }
      return Status::success();
    });
    if (!s.ok()) return s;
    costs->assign(C, std::numeric_limits<double>::infinity());
    for (size_t c = 0; c < C; ++c) {
      double e = 0, n = 0;
      for (size_t p = 0; p < N; ++p) e += se[p * C + c], n += px[p * C + c];
      if (n > 0) (*costs)[c] = e / n;
    }
    return Status::success();
  };
  const size_t zero = static_cast<size_t>(std::find(candidates.begin(), candidates.end(), 0.0) - candidates.begin());
  double before = 0, after = 0;
  for (size_t g = 0; g < groups.size(); ++g) {
    std::vector<double> costs;
    st = group_costs(g, &costs);
    if (!st.ok()) return st;
    if (std::isfinite(costs[zero])) before += costs[zero];
  }
  for (int sweep = 0; sweep < 2; ++sweep)
    for (size_t g = 0; g < groups.size(); ++g) {
      std::vector<double> costs;
      st = group_costs(g, &costs);
      if (!st.ok()) return st;
      size_t best = 0;
      for (size_t c = 1; c < costs.size(); ++c)
        if (costs[c] < costs[best] - 1e-12) best = c;
      if (!std::isfinite(costs[best])) continue;   // no triangle of the group faces both cameras
      chosen[g] = candidates[best];
      if (sweep == 1) after += costs[best];
    }
  // Fold the multiples into the vertices' combinations.
  double d_mm = 0;
  for (size_t p = 0; p < N; ++p) d_mm += 1000.0 * cv::norm(proto_shapes_[p].points[33] - proto_shapes_[p].points[30]);
  d_mm /= static_cast<double>(std::max<size_t>(1, N));
  rep_->vertex_depth_multiples.clear();
  rep_->vertex_depth_mm.clear();
  for (size_t g = 0; g < groups.size(); ++g) {
    rep_->vertex_depth_multiples.push_back(chosen[g]);
    rep_->vertex_depth_mm.push_back(chosen[g] * d_mm);
    if (chosen[g] == 0.0) continue;
    for (uint32_t v : groups[g]) {
      std::map<int, double> c;
      for (const auto& [id, w] : topo_.vertices[v].combination) c[id] += w;
      c[33] += chosen[g];
      c[30] -= chosen[g];
      topo_.vertices[v].combination.assign(c.begin(), c.end());
    }
  }
  rep_->vertex_depth_error_before = before / static_cast<double>(groups.size());
  rep_->vertex_depth_error_after = after / static_cast<double>(groups.size());
  std::string list;
  for (size_t g = 0; g < groups.size(); ++g) list += cv::format("%s%.1f", g ? ", " : "", rep_->vertex_depth_mm[g]);
  say(cv::format("  added vertices' depth from both views: %s mm behind their landmarks' blend; two-view error %.1f -> %.1f",
                 list.c_str(), rep_->vertex_depth_error_before, rep_->vertex_depth_error_after));
  return Status::success();
}

Status Exporter::step_pdm() {
  const size_t N = proto_frames_.size();
  proto_shapes_.assign(N, {});
  Status st = parallel_for(static_cast<long>(N), opt_.threads, "pdm", [&](long i) {
    const uint32_t f = proto_frames_[static_cast<size_t>(i)];
    Status s = triangulate_landmarks(rig_, lm_[f][0], lm_[f][1], &proto_shapes_[static_cast<size_t>(i)], epipolar_gate_px_);
    if (!s.ok()) s.frame = f;
    return s;
  });
  if (!st.ok()) return st;
  st = refine_vertex_depths();
  if (!st.ok()) return st;
  const LandmarkSet set = default_landmark_set();
  const Shape3D& ref = proto_shapes_[0];
  // Head centre: centroid of the reference's triangulated rigid landmarks (model-space origin).
  cv::Vec3d c(0, 0, 0);
  int nc = 0;
  for (int id : set.rigid)
    if (ref.source[static_cast<size_t>(id)] == PointSource::kTriangulated) {
      c += ref.points[static_cast<size_t>(id)];
      ++nc;
    }
  if (nc < 4) return Status::error("pdm", "fewer than 4 rigid landmarks triangulated in the reference frame", reference_frame_);
  head_centre_ = c / nc;
  cams_ = model_cameras(rig_, head_centre_);
  // Procrustes on the rigid landmarks (rotation + translation: the shapes are metric already).
  std::vector<Eigen::VectorXd> shapes;
  std::array<cv::Vec3d, kLandmarkCount> rigid_sum{};
  std::array<int, kLandmarkCount> rigid_n{};
  double rms_sum = 0;
  int filled = 0, occluded = 0, estimated = 0;
  for (size_t p = 0; p < N; ++p) {
    const Shape3D& s = proto_shapes_[p];
    std::vector<cv::Vec3d> a, b;
    for (int id : set.rigid) {
      const size_t ii = static_cast<size_t>(id);
      if (s.source[ii] == PointSource::kTriangulated && ref.source[ii] == PointSource::kTriangulated) {
        a.push_back(s.points[ii]);
        b.push_back(ref.points[ii]);
      }
    }
    RigidTransform T;
    st = procrustes(a, b, false, &T);
    if (!st.ok()) return Status::error("pdm", "Procrustes on the rigid landmarks: " + st.message, proto_frames_[p]);
    std::array<cv::Vec3d, kLandmarkCount> model{};
    for (int i = 0; i < kLandmarkCount; ++i) {
      const size_t ii = static_cast<size_t>(i);
      model[ii] = kGltfFromCv * (T.apply(s.points[ii]) - head_centre_);
    }
    for (int id = 0; id < kLandmarkCount; ++id) {
      const size_t ii = static_cast<size_t>(id);
      if (s.source[ii] != PointSource::kMissing) {
        rigid_sum[ii] += model[ii];
        ++rigid_n[ii];
      }
    }
    for (int id : set.non_rigid)
      if (s.source[static_cast<size_t>(id)] == PointSource::kMissing)
        return Status::error("pdm", "non-rigid landmark " + std::to_string(id) +
                                        " could not be recovered (seen in neither view, or in one view without a triangulated "
                                        "mirror partner or a symmetry plane)", proto_frames_[p]);
    const std::vector<cv::Vec3d> v = topo_.evaluate_3d(model);
    Eigen::VectorXd V(3 * static_cast<Eigen::Index>(v.size()));
    for (size_t k = 0; k < v.size(); ++k)
      for (int d = 0; d < 3; ++d) V[3 * static_cast<Eigen::Index>(k) + d] = v[k][d];
    shapes.push_back(V);
    if (p == 0) reference_model_ = model;
    rms_sum += reprojection_rms(rig_, s, lm_[proto_frames_[p]][0], lm_[proto_frames_[p]][1]);
    filled += s.count(PointSource::kSymmetry);
    occluded += s.count(PointSource::kOccluded);
    estimated += s.count(PointSource::kEstimated);
  }
  for (int id = 0; id < kLandmarkCount; ++id) {
    const size_t ii = static_cast<size_t>(id);
    rigid_model_[ii] = rigid_n[ii] > 0 ? rigid_sum[ii] / rigid_n[ii] : reference_model_[ii];
  }
  rep_->prototype_reprojection_rms_px = rms_sum / static_cast<double>(N);
  rep_->symmetry_filled_points = filled;
  rep_->occluded_triangulated_points = occluded;
  rep_->depth_estimated_points = estimated;
  if (estimated > 0)
    rep_->warnings.push_back(cv::format("%d prototype landmarks are seen in the frontal view only and have no mirror partner: "
                                        "their depth is that of the nearest recovered landmark (%.1f per prototype)",
                                        estimated, estimated / static_cast<double>(N)));
  if (occluded > 0)
    rep_->warnings.push_back(cv::format("%d prototype landmarks are marked occluded in both views and were triangulated "
                                        "from their annotated positions (%.1f per prototype)", occluded,
                                        occluded / static_cast<double>(N)));
  st = build_pdm(shapes, opt_.variance_kept, opt_.modes, &pdm_);
  if (!st.ok()) return st;
  // Modes below the noise (noise_eigenvalue_threshold, docs/exporter-decisions.md): where the
  // 95 % rule keeps modes below it, they are dropped (noisy landmarks otherwise give as many modes
  // as there is room for); `--modes N` keeps N.
  if (opt_.modes <= 0 && N >= 4) {
    const double threshold = noise_eigenvalue_threshold(shapes);
    int above = 0;
    while (above < pdm_.mode_count() && pdm_.eigenvalues[above] > threshold) ++above;
    rep_->pdm_noise_threshold_m2 = threshold;
    rep_->pdm_modes_above_noise = above;
    const int keep = std::max(1, above);   // the mouth needs a mode to move
    if (keep < pdm_.mode_count()) {
      say(cv::format("  %d of the %d shape modes that keep %.0f %% of the variance lie below the noise threshold "
                     "(eigenvalue %.3g m^2); %d are kept",
                     pdm_.mode_count() - above, pdm_.mode_count(), 100.0 * opt_.variance_kept, threshold, keep));
      st = build_pdm(shapes, opt_.variance_kept, keep, &pdm_);
      if (!st.ok()) return st;
    }
  }
  rep_->pdm_modes = pdm_.mode_count();
  rep_->pdm_vertices = pdm_.vertex_count();
  rep_->pdm_cumulative = pdm_.cumulative;
  for (int k = 0; k < pdm_.mode_count(); ++k) rep_->pdm_eigenvalues.push_back(pdm_.eigenvalues[k]);
  rep_->triangles_3d = static_cast<int>(topo_.triangles.size());
  say(cv::format("  %d shape modes keep %.1f %% of the variance; %d vertices, %d triangles; prototype reprojection RMS %.3f px, %d symmetry-filled, %d occluded, %d depth-estimated points",
                 pdm_.mode_count(), 100.0 * pdm_.cumulative[static_cast<size_t>(pdm_.mode_count() - 1)],
                 pdm_.vertex_count(), rep_->triangles_3d, rep_->prototype_reprojection_rms_px, filled, occluded, estimated));
  return Status::success();
}

// --- step 5: layouts and shape-normalized prototypes ---------------------------------------------

Status Exporter::step_layouts() {
  std::vector<cv::Vec3d> mean_v;
  for (int i = 0; i < pdm_.vertex_count(); ++i) mean_v.emplace_back(pdm_.mean[3 * i], pdm_.mean[3 * i + 1], pdm_.mean[3 * i + 2]);
  const size_t N = proto_frames_.size();
  for (int v = 0; v < 2; ++v) {
    const auto vis = visible_triangles(cams_[static_cast<size_t>(v)], mean_v, topo_.triangles);
    if (vis.empty()) return Status::error("layout", "no triangle of the mean shape is visible in view " + std::to_string(v));
    std::vector<cv::Point2d> px;
    for (const auto& X : mean_v) px.push_back(project(cams_[static_cast<size_t>(v)], X));
    subject_.layouts[static_cast<size_t>(v)] = make_layout(px, vis, opt_.layout_size);
    subject_.prototypes[static_cast<size_t>(v)].assign(N, cv::Mat());
    rep_->triangles_visible[static_cast<size_t>(v)] = static_cast<int>(vis.size());
  }
  // With a clean plate, the reference's mouth and jaw are lifted off the set where at least a
  // quarter of the other prototype frames show the set (rigid_part.h): in profile, the lips and
  // chin of the closed reference mouth stood where an open one leaves the wall visible. The other
  // frames' subject masks are taken as they are decoded for the layouts.
  std::array<cv::Mat, 2> plates;
  std::array<std::vector<cv::Mat>, 2> subject_masks;
  for (uint32_t v = 0; v < 2; ++v) {
    if (!corpus_.has_plate(v)) continue;
    const format::Error e = corpus_.load_plate(v, &plates[v]);
    if (!e.ok()) return Status::error("corpus", e.to_string());
    subject_masks[v].assign(N > 0 ? N - 1 : 0, cv::Mat());
  }
  Status st = parallel_for(static_cast<long>(N) * 2, opt_.threads, "layout", [&](long k) {
    const size_t p = static_cast<size_t>(k / 2);
    const int v = static_cast<int>(k % 2);
    cv::Mat img;
    Status s = load_image(proto_frames_[p], v, &img);
    if (!s.ok()) return s;
    subject_.prototypes[static_cast<size_t>(v)][p] =
        warp_to_layout(subject_.layouts[static_cast<size_t>(v)], img, shape_in_view(proto_shapes_[p], v));
    if (p == 0) subject_.reference_frames[static_cast<size_t>(v)] = img;
    else if (!plates[static_cast<size_t>(v)].empty())
      subject_masks[static_cast<size_t>(v)][p - 1] = subject_mask(img, plates[static_cast<size_t>(v)]);
    return Status::success();
  });
  if (!st.ok()) return st;
  // head_shell, with clean plates of both views: the rigid part reaches out to the subject's
  // outline in the frontal reference frame, and the background frames leave out what it draws
  // (rigid_part.h).
  if (opt_.head_shell && !plates[0].empty() && !plates[1].empty()) {
    plates_ = plates;
    silhouette_ = subject_mask(subject_.reference_frames[0], plates[0]);
  }
  for (size_t v = 0; v < 2; ++v) {
    if (plates[v].empty()) continue;
    cv::Mat lifted;
    const int n = lift_mouth_off_the_set(subject_.reference_frames[v], plates[v], shape_in_view(proto_shapes_[0], static_cast<int>(v)),
                                         topo_.triangles, subject_masks[v], 0.25, &lifted);
    subject_.reference_frames[v] = lifted;
    rep_->reference_lifted_px[v] = n;
    say(cv::format("  clean plate of view %d: %d px of the reference's mouth and jaw lifted off the set", static_cast<int>(v) + 1, n));
  }
  build_texture_basis();
  say(cv::format("  layouts %dx%d; visible triangles %d (frontal) / %d (half-profile)", opt_.layout_size.width,
                 opt_.layout_size.height, rep_->triangles_visible[0], rep_->triangles_visible[1]));
  return Status::success();
}

// The texture basis of the fit, on every texture_fit_step-th layout pixel.
void Exporter::build_texture_basis() {
  std::array<std::vector<cv::Mat>, 2> sub;
  std::array<cv::Mat, 2> sub_mask;
  for (size_t v = 0; v < 2; ++v) {
    for (const cv::Mat& m : subject_.prototypes[v]) sub[v].push_back(subsample(m, opt_.texture_fit_step));
    sub_mask[v] = subsample(subject_.layouts[v].mask, opt_.texture_fit_step);
  }
  basis_ = TextureBasis(sub, sub_mask);
}

// --- step 6: fitting (section 3, eq. 10-11) --------------------------------------------------------

// The texture weights of one frame whose shape is fitted: both views warped into the layouts
// (every texture_fit_step-th pixel) and blended on the simplex.
Status Exporter::solve_texture(const std::array<cv::Mat, 2>& images, const ShapeFit& shape,
                               const Eigen::VectorXd& start, FrameParams* out) const {
  std::array<cv::Mat, 2> frames;
  for (int v = 0; v < 2; ++v)
    frames[static_cast<size_t>(v)] =
        warp_to_layout_subsampled(subject_.layouts[static_cast<size_t>(v)], images[static_cast<size_t>(v)],
                                  fitter_->project_vertices(v, shape.pose, shape.s), opt_.texture_fit_step);
  out->texture_rms = basis_.solve(frames, start, &out->t);
  return Status::success();
}

// The masked texels of both views (texel_) of one frame warped into the layouts at full resolution.
Status Exporter::warp_texels(uint32_t frame, const ShapeFit& shape, std::vector<uint8_t>* x) const {
  x->resize(texel_[0].size() + texel_[1].size());
  size_t k = 0;
  for (int v = 0; v < 2; ++v) {
    cv::Mat img;
    Status s = load_image(frame, v, &img);
    if (!s.ok()) return s;
    const cv::Mat w = warp_to_layout(subject_.layouts[static_cast<size_t>(v)], img,
                                     fitter_->project_vertices(v, shape.pose, shape.s));
    const uint8_t* p = w.ptr<uint8_t>();
    for (int off : texel_[static_cast<size_t>(v)]) (*x)[k++] = p[off];
  }
  return Status::success();
}

// The same weights as solve_texture, from the texels of warp_texels: the subsampled layouts hold
// the same values at every texel of weight > 0 (the fit weighs the rest by 0).
void Exporter::solve_texels(const std::vector<uint8_t>& x, const Eigen::VectorXd& start, FrameParams* out) const {
  std::array<cv::Mat, 2> frames;
  size_t k = 0;
  for (size_t v = 0; v < 2; ++v) {
    cv::Mat full = cv::Mat::zeros(subject_.layouts[v].size, CV_8UC3);
    uint8_t* p = full.ptr<uint8_t>();
    for (int off : texel_[v]) p[off] = x[k++];
    frames[v] = subsample(full, opt_.texture_fit_step);
  }
  out->texture_rms = basis_.solve(frames, start, &out->t);
}

// The prototype images refined for the blends (docs/exporter-decisions.md): with the texture
// weights t_f of the training frames held, every prototype but the reference becomes the
// per-texel least-squares solution of sum_f |x_f - sum_i t_fi P_i|^2 (x_f the frame warped into
// the layout through its fitted mesh), pulled lightly towards its previous image
// (kPrototypePull); then the weights are fitted again under the new prototypes. Prototype 0 is the
// reference (the texture-space step puts it first) and stays as recorded. Alternated up to prototype_rounds times
// (stopping once a round lowers the texture RMS median by less than kPrototypeMinGain), after
// which every fitted frame is fitted once more. The sums run over fixed chunks of frames in frame
// order, split over texel ranges between the threads, so the result does not depend on the thread
// count. cache[i] holds frame slot i's texels when they fit in memory (else they are decoded again).
Status Exporter::refine_prototypes(std::vector<FrameParams>* results, const std::vector<std::vector<uint8_t>>& cache) {
  const int N = static_cast<int>(proto_frames_.size());
  std::vector<size_t> used;   // slots of the training frames fitted from their landmarks
  for (size_t i = 0; i < fit_frames_.size(); ++i)
    if ((*results)[i].fitted && !(*results)[i].texture_only && !held_out_[fit_frames_[i]]) used.push_back(i);
  if (N < 2 || used.size() < static_cast<size_t>(4 * N)) {
    say(cv::format("  prototypes kept as recorded (%zu training frames with landmarks, fewer than 4 per prototype)",
                   used.size()));
    return Status::success();
  }
  auto median_rms = [&] {
    std::vector<double> r;
    for (size_t i : used) r.push_back((*results)[i].texture_rms);
    return median(r);
  };
  const double rms0 = median_rms();
  double rms_last = rms0;
  int rounds = 0;
  const size_t D0 = texel_[0].size(), D = D0 + texel_[1].size();
  constexpr size_t kChunk = 32;
  constexpr long kRanges = 16;
  std::vector<std::vector<uint8_t>> local(kChunk);
  std::vector<const std::vector<uint8_t>*> xs(kChunk);
  for (int round = 0; round < opt_.prototype_rounds; ++round) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
    std::vector<double> B(static_cast<size_t>(N) * D, 0.0);   // N rows over the masked texels
    for (size_t c0 = 0; c0 < used.size(); c0 += kChunk) {
      const size_t n = std::min(kChunk, used.size() - c0);
      Status st = parallel_for(static_cast<long>(n), opt_.threads, "fitting", [&](long jj) {
        const size_t j = static_cast<size_t>(jj), i = used[c0 + j];
        FrameParams& r = (*results)[i];
        if (cache[i].empty()) {
          Status s = warp_texels(fit_frames_[i], r.shape, &local[j]);
          if (!s.ok()) return s;
          xs[j] = &local[j];
        } else {
          xs[j] = &cache[i];
        }
        if (round > 0) solve_texels(*xs[j], r.t, &r);   // the weights under the previous round's prototypes
        return Status::success();
      });
      if (!st.ok()) return st;
      for (size_t j = 0; j < n; ++j) A += (*results)[used[c0 + j]].t * (*results)[used[c0 + j]].t.transpose();
      st = parallel_for(kRanges, opt_.threads, "fitting", [&](long q) {
        const size_t k0 = D * static_cast<size_t>(q) / kRanges, k1 = D * static_cast<size_t>(q + 1) / kRanges;
        for (size_t j = 0; j < n; ++j) {
          const Eigen::VectorXd& t = (*results)[used[c0 + j]].t;
          const uint8_t* x = xs[j]->data();
          for (int a = 0; a < N; ++a) {
            const double w = t[a];
            if (w <= 0) continue;
            double* row = B.data() + static_cast<size_t>(a) * D;
            for (size_t k = k0; k < k1; ++k) row[k] += w * x[k];
          }
        }
        return Status::success();
      });
      if (!st.ok()) return st;
    }
    const double rms_before = median_rms();
    if (round > 0 && rms_before > rms_last * (1.0 - kPrototypeMinGain)) break;   // converged
    rms_last = rms_before;
    ++rounds;
    // The free prototypes 1..N-1 with the reference held:
    // (A_ff + mu I) P_f = B_f - A_f0 P_0 + mu P_f(recorded or previous).
    const int F = N - 1;
    const double mu = kPrototypePull * A.trace() / N;
    const Eigen::MatrixXd M = A.bottomRightCorner(F, F) + mu * Eigen::MatrixXd::Identity(F, F);
    const Eigen::MatrixXd Minv = M.ldlt().solve(Eigen::MatrixXd::Identity(F, F));
    std::array<std::vector<cv::Mat>, 2> next;
    for (size_t v = 0; v < 2; ++v)
      for (const cv::Mat& m : subject_.prototypes[v]) next[v].push_back(m.clone());
    Status st = parallel_for(kRanges, opt_.threads, "fitting", [&](long q) {
      const size_t k0 = D * static_cast<size_t>(q) / kRanges, k1 = D * static_cast<size_t>(q + 1) / kRanges;
      Eigen::VectorXd rhs(F);
      for (size_t k = k0; k < k1; ++k) {
        const size_t v = k < D0 ? 0 : 1;
        const int off = texel_[v][k - (v == 0 ? 0 : D0)];
        const std::vector<cv::Mat>& P = subject_.prototypes[v];
        const double p0 = P[0].ptr<uint8_t>()[off];
        for (int a = 1; a < N; ++a)
          rhs[a - 1] = B[static_cast<size_t>(a) * D + k] - A(a, 0) * p0 + mu * P[static_cast<size_t>(a)].ptr<uint8_t>()[off];
        const Eigen::VectorXd p = Minv * rhs;
        for (int a = 1; a < N; ++a)
          next[v][static_cast<size_t>(a)].ptr<uint8_t>()[off] =
              static_cast<uint8_t>(std::clamp(std::lround(p[a - 1]), 0L, 255L));
      }
      return Status::success();
    });
    if (!st.ok()) return st;
    subject_.prototypes = std::move(next);
    build_texture_basis();
    say(cv::format("  prototypes refined for the blends, round %d (texture RMS median %.2f before it)", round + 1,
                   rms_before));
  }
  // Every frame fitted from its landmarks (held-out ones included), under the final prototypes.
  Status st = parallel_for(static_cast<long>(fit_frames_.size()), opt_.threads, "fitting", [&](long ii) {
    const size_t i = static_cast<size_t>(ii);
    FrameParams& r = (*results)[i];
    if (!r.fitted || r.texture_only) return Status::success();
    if (!cache[i].empty()) {
      solve_texels(cache[i], r.t, &r);
      return Status::success();
    }
    std::vector<uint8_t> x;
    Status s = warp_texels(fit_frames_[i], r.shape, &x);
    if (!s.ok()) return s;
    solve_texels(x, r.t, &r);
    return Status::success();
  });
  if (!st.ok()) return st;
  rep_->prototype_rounds = rounds;
  rep_->fit_texture_rms_median_recorded_prototypes = rms0;
  say(cv::format("  prototypes refined for the blends (%d rounds over %zu training frames): texture RMS median %.2f -> %.2f (0-255)",
                 rounds, used.size(), rms0, median_rms()));
  return Status::success();
}

Status Exporter::step_fitting() {
  ShapeFitModel fm;
  fm.cameras = cams_;
  fm.pdm = pdm_;
  fm.topology = topo_;
  fm.rigid_model = rigid_model_;
  fm.rigid_ids = default_landmark_set().rigid;
  fm.prior_weight = fit_prior_weight_px(fm.prior_weight, rep_->landmark_noise_px);
  fm.huber_px = fit_huber_px(fm.huber_px, rep_->landmark_noise_px);
  rep_->fit_prior_weight_px = fm.prior_weight;
  rep_->fit_huber_px = fm.huber_px;
  fitter_ = std::make_unique<ShapeFitter>(fm);
  const int N = static_cast<int>(proto_frames_.size());
  auto nearest_prototype = [&](const Eigen::VectorXd& s) {
    Eigen::VectorXd t = Eigen::VectorXd::Zero(N);
    int best = 0;
    double bd = 1e300;
    for (int i = 0; i < N; ++i) {
      const double d = PointDistributionModel::mahalanobis(s, pdm_.coefficients.row(i).transpose());
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    t[best] = 1;
    return t;
  };
  auto texture_solve = [&](uint32_t f, const ShapeFit& shape, const Eigen::VectorXd& start, FrameParams* out) {
    std::array<cv::Mat, 2> img;
    for (int v = 0; v < 2; ++v) {
      Status s = load_image(f, v, &img[static_cast<size_t>(v)]);
      if (!s.ok()) return s;
    }
    return solve_texture(img, shape, start, out);
  };
  std::vector<FrameParams> results(fit_frames_.size());
  // Refining the prototypes needs each frame's full-resolution texels again every round: they are
  // kept from this pass when they fit in texel_cache_mb, else decoded again.
  const bool refine = opt_.prototype_rounds > 0;
  std::vector<std::vector<uint8_t>> cache(fit_frames_.size());
  bool caching = false;
  if (refine) {
    for (size_t v = 0; v < 2; ++v) {
      texel_[v].clear();
      const cv::Mat& m = subject_.layouts[v].mask;
      for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x < m.cols; ++x)
          if (m.at<uint8_t>(y, x) > 0)
            for (int c = 0; c < 3; ++c) texel_[v].push_back((y * m.cols + x) * 3 + c);
    }
    const double need = static_cast<double>(fit_frames_.size()) * static_cast<double>(texel_[0].size() + texel_[1].size());
    caching = need <= opt_.texel_cache_mb * 1024.0 * 1024.0;
    if (!caching)
      say(cv::format("  the frames' layout texels need %.0f MB, more than --texel-cache-mb %.0f: every refinement round decodes the frames again",
                     need / (1024.0 * 1024.0), opt_.texel_cache_mb));
  }
  Status st = parallel_for(static_cast<long>(fit_frames_.size()), opt_.threads, "fitting", [&](long i) {
    const uint32_t f = fit_frames_[static_cast<size_t>(i)];
    FrameParams& r = results[static_cast<size_t>(i)];
    const auto& l = lm_[f];
    if (l[0].visible_count() + l[1].visible_count() < 12) {
      r.texture_only = true;
      return Status::success();
    }
    Status s = fitter_->fit(l[0], l[1], nullptr, &r.shape);
    if (!s.ok()) {
      s.frame = f;
      return s;
    }
    if (caching) {
      std::vector<uint8_t>& x = cache[static_cast<size_t>(i)];
      s = warp_texels(f, r.shape, &x);
      if (!s.ok()) return s;
      solve_texels(x, nearest_prototype(r.shape.s), &r);
    } else {
      s = texture_solve(f, r.shape, nearest_prototype(r.shape.s), &r);
      if (!s.ok()) return s;
    }
    r.fitted = true;
    return Status::success();
  });
  if (!st.ok()) return st;
  if (refine) {
    st = refine_prototypes(&results, cache);
    if (!st.ok()) return st;
    std::vector<std::vector<uint8_t>>().swap(cache);
  }
  // Frames without landmarks: from texture alone, seeded by their neighbour in the utterance
  // (sequential, in frame order, so it is deterministic).
  long texture_only = 0;
  std::map<uint32_t, size_t> slot;
  for (size_t i = 0; i < fit_frames_.size(); ++i) slot[fit_frames_[i]] = i;
  for (const Utterance& u : corpus_.utterances()) {
    for (uint32_t f = u.first_frame; f <= u.last_frame; ++f) {
      auto it = slot.find(f);
      if (it == slot.end()) continue;
      FrameParams& r = results[it->second];
      if (!r.texture_only) continue;
      ++texture_only;
      // Seed: the previous fitted frame, else the next, else the reference prototype.
      const FrameParams* seed = nullptr;
      for (uint32_t g = f; g > u.first_frame && !seed; --g) {
        const FrameParams& q = results[slot[g - 1]];
        if (q.fitted) seed = &q;
      }
      for (uint32_t g = f + 1; g <= u.last_frame && !seed; ++g) {
        const FrameParams& q = results[slot[g]];
        if (q.fitted) seed = &q;
      }
      ShapeFit shape;
      shape.s = seed ? seed->shape.s : Eigen::VectorXd(pdm_.coefficients.row(0).transpose());
      if (seed) shape.pose = seed->shape.pose;
      Eigen::VectorXd start = seed ? seed->t : nearest_prototype(shape.s);
      for (int iter = 0; iter < 2; ++iter) {
        st = texture_solve(f, shape, start, &r);
        if (!st.ok()) return st;
        shape.s = pdm_.coefficients.transpose() * r.t;   // S from the texture: sum_i t_i S_i
        start = r.t;
      }
      shape.rms_px = -1;
      r.shape = shape;
      r.fitted = true;
    }
  }
  if (texture_only > 0)
    rep_->warnings.push_back(std::to_string(texture_only) + " frames have no landmarks and were fitted from texture alone");
  std::vector<double> lm_rms, tex_rms;
  for (size_t i = 0; i < fit_frames_.size(); ++i) {
    const uint32_t f = fit_frames_[i];
    params_[f] = results[i];
    FrameFitRecord rec;
    rec.frame = f;
    rec.texture_only = results[i].texture_only;
    rec.landmark_rms_px = results[i].texture_only ? -1 : results[i].shape.rms_px;
    rec.texture_rms = results[i].texture_rms;
    rec.held_out = held_out_[f] != 0;
    rep_->fits.push_back(rec);
    if (!rec.texture_only) lm_rms.push_back(rec.landmark_rms_px);
    tex_rms.push_back(rec.texture_rms);
  }
  rep_->fit_landmark_rms_median_px = median(lm_rms);
  rep_->fit_texture_rms_median = median(tex_rms);
  say(cv::format("  %zu frames fitted: landmark RMS median %.3f px, texture RMS median %.2f (0-255)",
                 fit_frames_.size(), rep_->fit_landmark_rms_median_px, rep_->fit_texture_rms_median));
  return Status::success();
}

// --- step 7: trajectory model (section 4) -----------------------------------------------------------

Status Exporter::step_trajectory() {
  const auto& utts = corpus_.utterances();
  const int K = pdm_.mode_count(), N = static_cast<int>(proto_frames_.size());
  const double rate = corpus_.manifest().frame_rate_hz;
  traj_utts_.assign(utts.size(), {});
  for (size_t u = 0; u < utts.size(); ++u) {
    TrajectoryUtterance& tu = traj_utts_[u];
    tu.id = utts[u].id;
    tu.frame_rate_hz = rate;
    const format::Error e = corpus_.load_alignment(utts[u], &tu.phonemes);
    if (!e.ok()) return Status::error("trajectory", "utterance " + utts[u].id + ": " + e.to_string());
    tu.parameters.resize(utts[u].frame_count(), K + N);
    for (uint32_t i = 0; i < utts[u].frame_count(); ++i) {
      const FrameParams& p = params_.at(utts[u].first_frame + i);
      tu.parameters.row(i).head(K) = p.shape.s.transpose();
      tu.parameters.row(i).tail(N) = p.t.transpose();
    }
  }
  const bool arpabet = corpus_.manifest().phoneme_set == PhonemeSet::kArpabet;
  const PhonemeClassTable table = phoneme_classes_for_language(corpus_.manifest().language, arpabet);
  std::vector<TrajectoryUtterance> train, val, all_train;
  const size_t n_val = train_utts_.size() >= 3 ? std::max<size_t>(1, train_utts_.size() / 5) : 0;
  for (size_t i = 0; i < train_utts_.size(); ++i) {
    all_train.push_back(traj_utts_[train_utts_[i]]);
    (i + n_val < train_utts_.size() ? train : val).push_back(traj_utts_[train_utts_[i]]);
  }
  TrajectoryOptions to;
  to.shape_dimensions = static_cast<uint32_t>(K);
  to.min_symbol_frames = kMinSymbolFrames;
  // Diagonal and full class covariances over the shape part (with the sample means); the full
  // ones are kept only when they lower the validation RMSE by at least 1 %
  // (docs/exporter-decisions.md).
  TrajectoryModel tuned, tuned_full;
  Status st = train_trajectory_model(table, train, val, to, &tuned);
  if (!st.ok()) return st;
  TrajectoryOptions to_full = to;
  to_full.full_shape_covariance = true;
  st = train_trajectory_model(table, train, val, to_full, &tuned_full);
  if (!st.ok()) return st;
  rep_->diagonal_validation_rmse = tuned.validation_rmse;
  rep_->full_covariance_validation_rmse = tuned_full.validation_rmse;
  if (tuned_full.validation_rmse < 0.99 * tuned.validation_rmse) {
    tuned = std::move(tuned_full);
    to = to_full;
  }
  // Then the class means of the kept model refined for the planner, each group's lambda chosen
  // again with them (docs/exporter-decisions.md).
  if (opt_.refine_means) {
    to.shape_mean_gamma_grid = to.texture_mean_gamma_grid = {0.01, 0.03, 0.1, 0.3, 1.0, 3.0};
    st = train_trajectory_model(table, train, val, to, &tuned);
    if (!st.ok()) return st;
  }
  rep_->full_shape_covariance = to.full_shape_covariance;
  // Final Gaussians on every training utterance, with the lambda found on the validation split.
  TrajectoryOptions final_opt = to;
  final_opt.lambda_grid = {tuned.shape_lambda};
  final_opt.texture_lambda_grid = {tuned.texture_lambda};
  final_opt.shape_mean_gamma_grid.clear();
  final_opt.texture_mean_gamma_grid.clear();
  if (std::isfinite(tuned.shape_mean_gamma)) final_opt.shape_mean_gamma_grid = {tuned.shape_mean_gamma};
  if (std::isfinite(tuned.texture_mean_gamma)) final_opt.texture_mean_gamma_grid = {tuned.texture_mean_gamma};
  TrajectoryModel model;
  st = train_trajectory_model(table, all_train, {}, final_opt, &model);
  if (!st.ok()) return st;
  model.lambda_curve = tuned.lambda_curve;
  model.shape_lambda_curve = tuned.shape_lambda_curve;
  model.texture_lambda_curve = tuned.texture_lambda_curve;
  model.validation_rmse = tuned.validation_rmse;
  for (const std::string& w : model.warnings) rep_->warnings.push_back(w);
  rep_->smoothness = model.smoothness;
  rep_->smoothness_order = model.order;
  rep_->lambda_curve = model.lambda_curve;
  rep_->shape_lambda = model.shape_lambda;
  rep_->texture_lambda = model.texture_lambda;
  rep_->shape_lambda_curve = model.shape_lambda_curve;
  rep_->texture_lambda_curve = model.texture_lambda_curve;
  rep_->split_symbols = model.split_symbols;
  rep_->validation_rmse = model.validation_rmse;
  rep_->shape_mean_gamma = tuned.shape_mean_gamma;
  rep_->shape_validation_rmse_sample_means = tuned.shape_rmse_sample_means;
  rep_->shape_validation_rmse_refined = tuned.shape_rmse_refined;
  rep_->texture_mean_gamma = tuned.texture_mean_gamma;
  rep_->texture_validation_rmse_sample_means = tuned.texture_rmse_sample_means;
  rep_->texture_validation_rmse_refined = tuned.texture_rmse_refined;
  rep_->phoneme_classes = static_cast<int>(model.table.class_names.size());
  // Scale for the normalized RMSE: the per-dimension standard deviation of the training frames.
  const Eigen::VectorXd scale = trajectory_spread(all_train, K + N);
  // The dominance model (docs/exporter-decisions.md): fitted on the training split, with the final
  // classes and, to start from and pull towards, those classes' means from the training split
  // alone (refined as the final ones are), for each strength of its priors; the best on the
  // validation split is compared with the tuned Gaussians there (both in the split's spread
  // units) and, if it is at least 1 % better, fitted again on every training utterance starting
  // from it. A fit that fails leaves the asset with the Gaussians alone (a warning says so).
  DominanceModel dominance, split_dominance;   // the split's: what the texture by shape is chosen with
  const bool force_dominance = opt_.dominance == ExportOptions::Dominance::kOn;
  if (opt_.dominance != ExportOptions::Dominance::kOff && (!val.empty() || force_dominance)) {
    rep_->dominance_tried = true;
    const Eigen::VectorXd tscale = trajectory_spread(train, K + N);
    rep_->gaussian_validation_rmse = val.empty() ? -1 : planned_rmse(tuned, val, tscale);
    TrajectoryOptions split_opt = final_opt;
    split_opt.min_symbol_frames = 0;   // model.table's classes as they are
    TrajectoryModel split;
    std::string failure;
    st = train_trajectory_model(model.table, train, {}, split_opt, &split);
    if (!st.ok()) failure = st.to_string();
    else if (split.means.rows() != model.means.rows()) failure = "the training split has other phoneme classes";
    DominanceModel best;
    double best_rmse = std::numeric_limits<double>::infinity(), best_strength = 0;
    for (size_t g = 0; failure.empty() && !val.empty() && g < std::size(kDominancePriorStrengths); ++g) {
      const double strength = kDominancePriorStrengths[g];
      DominanceOptions dopt;
      dopt.threads = opt_.threads;
      dopt.weight_prior *= strength;
      dopt.target_prior *= strength;
      dopt.timing_prior *= strength;
      DominanceModel dv;
      st = train_dominance_model(model.table, split.means, train, dopt, &dv);
      if (!st.ok()) {
        failure = st.to_string();
        break;
      }
      const double r = dominance_rmse(dv, model.table, val, tscale);
      rep_->dominance_curve.emplace_back(strength, r);
      rep_->dominance_iterations += dv.iterations;
      rep_->dominance_seconds += dv.seconds;
      say(cv::format("  dominance model, prior strength %g: validation RMSE %.4f (%d LM iterations, %.1f s)", strength, r,
                     dv.iterations, dv.seconds));
      if (r >= 0 && r < best_rmse) best_rmse = r, best_strength = strength, best = std::move(dv);
    }
    rep_->dominance_validation_rmse = std::isfinite(best_rmse) ? best_rmse : -1;
    const bool validated = std::isfinite(best_rmse) && best_rmse < 0.99 * rep_->gaussian_validation_rmse;
    if (!std::isfinite(best_rmse)) best_strength = 1.0;   // nothing to choose on: the default priors
    rep_->dominance_prior_strength = best_strength;
    if (failure.empty() && (validated || force_dominance)) {
      split_dominance = best;
      DominanceOptions dopt;
      dopt.threads = opt_.threads;
      dopt.weight_prior *= best_strength;
      dopt.target_prior *= best_strength;
      dopt.timing_prior *= best_strength;
      const bool start = std::isfinite(best_rmse);
      if (start) dopt.max_iterations = kDominanceFinalIterations;
      st = train_dominance_model(model.table, model.means, all_train, dopt, &dominance, start ? &best : nullptr);
      if (st.ok()) {
        rep_->dominance_kept = true;
        rep_->dominance_iterations += dominance.iterations;
        rep_->dominance_seconds += dominance.seconds;
      } else {
        failure = st.to_string();
        dominance = DominanceModel();
        split_dominance = DominanceModel();   // the asset plans with the Gaussians
      }
    }
    if (!failure.empty()) rep_->warnings.push_back("dominance model not fitted (the asset plans with the Gaussians): " + failure);
    say(cv::format("  dominance model: validation RMSE %.4f against the Gaussians' %.4f (%d LM iterations, %.1f s): %s",
                   rep_->dominance_validation_rmse, rep_->gaussian_validation_rmse, rep_->dominance_iterations,
                   rep_->dominance_seconds,
                   !rep_->dominance_kept ? "not kept"
                   : validated           ? "kept, the SDK plans with it"
                                         : "kept as --dominance on asks, the SDK plans with it"));
  }
  // The texture by shape (FACET 1.4; docs/exporter-decisions.md): rows from the training split,
  // the (neighbours, blend) of a grid that plans the validation utterances' texture best with the
  // planner the asset will plan with (trained on the split), kept when that is at least 1 % below
  // the plan alone; then the rows are built again from every training utterance.
  ShapeTextureModel shape_texture;
  if (opt_.shape_texture != ExportOptions::ShapeTexture::kOff && !val.empty() && K > 0 && N > 0) {
    const auto t0 = std::chrono::steady_clock::now();
    rep_->shape_texture_tried = true;
    const Eigen::VectorXd tscale = trajectory_spread(train, K + N);
    std::vector<Eigen::MatrixXd> plans(val.size());
    for (size_t v = 0; v < val.size(); ++v) {
      const TrajectoryUtterance& tu = val[v];
      st = split_dominance.targets.size() > 0
               ? plan_with_dominance(split_dominance, model.table, tu.phonemes, rate, tu.parameters.rows(), &plans[v])
               : plan_with_model(tuned, tu.phonemes, rate, tu.parameters.rows(), tuned.smoothness, &plans[v]);
      if (!st.ok()) return st;
    }
    // The texture dimensions' RMSE over the validation frames, in the split's spread units, with
    // the weights clipped at 0 and renormalized as the SDK samples them (Trajectory::sample).
    auto texture_rmse = [&](const ShapeTextureModel* m, double* out) -> Status {
      double se = 0;
      long n = 0;
      for (size_t v = 0; v < val.size(); ++v) {
        Eigen::MatrixXd y = plans[v];
        if (m) {
          const Status s = apply_shape_texture_model(*m, K, &y);
          if (!s.ok()) return s;
        }
        for (Eigen::Index f = 0; f < y.rows(); ++f) {
          auto t = y.row(f).tail(N);
          t = t.cwiseMax(0.0);
          const double sum = t.sum();
          if (sum > 0) t /= sum;
        }
        const Eigen::MatrixXd e = (y.rightCols(N) - val[v].parameters.rightCols(N)) * tscale.tail(N).cwiseInverse().asDiagonal();
        se += e.squaredNorm();
        n += e.size();
      }
      *out = n ? std::sqrt(se / static_cast<double>(n)) : 0.0;
      return Status::success();
    };
    ShapeTextureModel trial;
    st = build_shape_texture_rows(train, K, {}, &trial);
    if (!st.ok()) return st;
    double plain = 0, best_rmse = std::numeric_limits<double>::infinity();
    st = texture_rmse(nullptr, &plain);
    if (!st.ok()) return st;
    int best_k = 0;
    double best_blend = 1.0;
    for (int k : kShapeTextureNeighbours)
      for (double b : kShapeTextureBlends) {
        if (k > trial.rows.rows()) continue;
        trial.neighbours = k;
        trial.blend = b;
        double r = 0;
        st = texture_rmse(&trial, &r);
        if (!st.ok()) return st;
        if (r < best_rmse - 1e-12) best_rmse = r, best_k = k, best_blend = b;
      }
    rep_->shape_texture_validation_rmse_plan = plain;
    rep_->shape_texture_validation_rmse = std::isfinite(best_rmse) ? best_rmse : plain;
    if (std::isfinite(best_rmse) && best_rmse < 0.99 * plain) {
      st = build_shape_texture_rows(all_train, K, {}, &shape_texture);
      if (!st.ok()) return st;
      shape_texture.neighbours = static_cast<int>(std::min<Eigen::Index>(best_k, shape_texture.rows.rows()));
      shape_texture.blend = best_blend;
      rep_->shape_texture_kept = true;
      rep_->shape_texture_rows = static_cast<int>(shape_texture.rows.rows());
      rep_->shape_texture_neighbours = shape_texture.neighbours;
      rep_->shape_texture_blend = best_blend;
    }
    rep_->shape_texture_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    say(cv::format("  texture by shape: validation texture RMSE %.4f planned, %.4f with %d neighbours, blend %.2f "
                   "(%.1f s): %s",
                   plain, rep_->shape_texture_validation_rmse, best_k, best_blend, rep_->shape_texture_seconds,
                   rep_->shape_texture_kept ? cv::format("kept, %d rows", rep_->shape_texture_rows).c_str() : "not kept"));
  }
  for (size_t u : held_utts_) {
    const TrajectoryUtterance& tu = traj_utts_[u];
    Eigen::MatrixXd y, step_y;
    st = plan_with_model(model, tu.phonemes, rate, tu.parameters.rows(), model.smoothness, &y);
    if (!st.ok()) return st;
    st = apply_shape_texture_model(shape_texture, K, &y);   // as the SDK plans (nothing without one)
    if (!st.ok()) return st;
    const double gaussian_rmse = trajectory_rmse(y, tu.parameters, scale);
    if (rep_->dominance_kept) {
      st = plan_with_dominance(dominance, model.table, tu.phonemes, rate, tu.parameters.rows(), &y);
      if (!st.ok()) return st;
      st = apply_shape_texture_model(shape_texture, K, &y);
      if (!st.ok()) return st;
    }
    std::vector<int> cls, runs;
    frame_classes(model.table, tu.phonemes, rate, tu.parameters.rows(), &cls, &runs);
    step_y.resize(tu.parameters.rows(), K + N);
    for (Eigen::Index i = 0; i < step_y.rows(); ++i) step_y.row(i) = model.means.row(cls[static_cast<size_t>(i)]);
    UtteranceError ue;
    ue.id = tu.id;
    ue.frames = static_cast<uint32_t>(tu.parameters.rows());
    ue.planned_rmse = trajectory_rmse(y, tu.parameters, scale);
    ue.gaussian_rmse = gaussian_rmse;
    ue.step_baseline_rmse = trajectory_rmse(step_y, tu.parameters, scale);
    rep_->held_out.push_back(ue);
  }
  subject_.trajectory = std::move(model);
  subject_.dominance = std::move(dominance);
  subject_.shape_texture = std::move(shape_texture);
  say(cv::format("  %d phoneme classes (%zu symbols with a class of their own), lambda %.4g shape / %.4g texture "
                 "(variance units, order %u), %s shape covariances, validation RMSE %.3f (diagonal %.3f, full %.3f)",
                 rep_->phoneme_classes, rep_->split_symbols.size(), rep_->shape_lambda, rep_->texture_lambda,
                 rep_->smoothness_order, rep_->full_shape_covariance ? "full" : "diagonal", rep_->validation_rmse,
                 rep_->diagonal_validation_rmse, rep_->full_covariance_validation_rmse));
  if (opt_.refine_means) {
    auto line = [&](const char* group, double gamma, double before, double after) {
      if (std::isfinite(gamma))
        say(cv::format("  %s means refined for the planner (gamma %.3g): validation %s RMSE %.3f -> %.3f", group, gamma,
                       group, before, after));
      else
        say(cv::format("  %s means: the sample means (no refinement lowered the validation RMSE)", group));
    };
    line("shape", rep_->shape_mean_gamma, rep_->shape_validation_rmse_sample_means, rep_->shape_validation_rmse_refined);
    line("texture", rep_->texture_mean_gamma, rep_->texture_validation_rmse_sample_means,
         rep_->texture_validation_rmse_refined);
  }
  return Status::success();
}

// --- steps 8-9: rigid part, packing (section 5) ------------------------------------------------------

Status Exporter::step_rigid_and_pack() {
  std::map<int, cv::Vec3d> mean_nr;
  for (size_t v = 0; v < topo_.vertices.size(); ++v)
    if (topo_.vertices[v].landmark >= 0)
      mean_nr[topo_.vertices[v].landmark] = {pdm_.mean[3 * static_cast<Eigen::Index>(v)],
                                             pdm_.mean[3 * static_cast<Eigen::Index>(v) + 1],
                                             pdm_.mean[3 * static_cast<Eigen::Index>(v) + 2]};
  Status st = build_rigid_part(rigid_model_, mean_nr, cams_, &subject_.rigid, silhouette_);
  if (!st.ok()) return st;
  if (!silhouette_.empty()) {
    // The backgrounds: the reference frames without what the head draws in their views.
    std::vector<cv::Vec3d> mean(topo_.vertices.size());
    for (size_t v = 0; v < mean.size(); ++v)
      for (int c = 0; c < 3; ++c) mean[v][c] = pdm_.mean[3 * static_cast<Eigen::Index>(v) + c];
    for (int v = 0; v < 2; ++v) {
      std::vector<cv::Point2d> face_px;
      for (const auto& X : mean) face_px.push_back(project(cams_[static_cast<size_t>(v)], X));
      subject_.background_frames[static_cast<size_t>(v)] = background_without_subject(
          subject_.reference_frames[static_cast<size_t>(v)], plates_[static_cast<size_t>(v)], subject_.rigid, v,
          cams_[static_cast<size_t>(v)], face_px, subject_.layouts[static_cast<size_t>(v)].triangles, v == 0 ? 3 : -2);
    }
  }
  subject_.name = corpus_.manifest().subject;
  subject_.language = corpus_.manifest().language;
  subject_.generator = "facet-export 0.1.0";
  subject_.frame_rate_hz = static_cast<float>(corpus_.manifest().frame_rate_hz);
  subject_.cameras = cams_;
  subject_.pdm = pdm_;
  subject_.topology = topo_;
  subject_.prototype_frames = proto_frames_;
  subject_.reference_prototype = 0;
  subject_.draco_rigid = opt_.draco;
  format::Asset asset;
  st = pack_asset(subject_, &asset);
  if (!st.ok()) return st;
  std::string text;
  st = write_validated_asset(asset, opt_.output_path, &text);
  if (!st.ok()) return st;
  rep_->asset_written = true;
  say("  wrote " + opt_.output_path + " (validated)");
  return Status::success();
}

// --- ground truth (synthetic subjects): 3-D landmark error -----------------------------------------

Status Exporter::step_truth() {
  std::vector<TruthFrame> truth;
  std::array<TruthCamera, 2> tcams;
  format::Error e = corpus_.load_truth_frames(&truth);
  if (!e.ok()) return Status::error("truth", e.to_string());
  e = corpus_.load_truth_cameras(&tcams);
  if (!e.ok()) return Status::error("truth", e.to_string());
  const format::Camera& c0 = tcams[0].camera;
  const cv::Matx33d R0(c0.R.data());
  const cv::Vec3d t0(c0.t.data());
  std::vector<double> aligned, direct;
  for (size_t p = 0; p < proto_frames_.size(); ++p) {
    const uint32_t f = proto_frames_[p];
    const TruthFrame* tf = nullptr;
    if (f < truth.size() && truth[f].frame == f) tf = &truth[f];
    for (size_t i = 0; !tf && i < truth.size(); ++i)
      if (truth[i].frame == f) tf = &truth[i];
    if (!tf || tf->landmarks_m.size() != static_cast<size_t>(kLandmarkCount)) continue;
    const cv::Matx33d Rp = euler_yxz(tf->yaw_rad, tf->pitch_rad, tf->roll_rad);
    const cv::Vec3d tp(tf->translation_m.data());
    std::vector<cv::Vec3d> ours, theirs, rigid_ours, rigid_theirs;
    const LandmarkSet set = default_landmark_set();
    std::vector<uint8_t> is_rigid(kLandmarkCount, 0);
    for (int id : set.rigid) is_rigid[static_cast<size_t>(id)] = 1;
    for (int i = 0; i < kLandmarkCount; ++i) {
      const size_t ii = static_cast<size_t>(i);
      if (proto_shapes_[p].source[ii] == PointSource::kMissing) continue;
      const auto& L = tf->landmarks_m[ii];
      const cv::Vec3d Xm(L[0], L[1], L[2]);
      ours.push_back(proto_shapes_[p].points[ii]);
      theirs.push_back(R0 * (Rp * Xm + tp) + t0);
      if (is_rigid[ii] && proto_shapes_[p].source[ii] == PointSource::kTriangulated) {
        rigid_ours.push_back(ours.back());
        rigid_theirs.push_back(theirs.back());
      }
    }
    // Rigid alignment on the triangulated rigid landmarks (as the PDM's own Procrustes step), so
    // the error of the estimated points does not move the frame.
    RigidTransform T;
    if (!procrustes(rigid_ours, rigid_theirs, false, &T).ok()) continue;
    for (size_t i = 0; i < ours.size(); ++i) {
      aligned.push_back(1000.0 * cv::norm(T.apply(ours[i]) - theirs[i]));
      direct.push_back(1000.0 * cv::norm(ours[i] - theirs[i]));
    }
  }
  rep_->landmark3d_points = static_cast<int>(aligned.size());
  rep_->landmark3d_median_mm = median(aligned);
  rep_->landmark3d_p90_mm = percentile(aligned, 0.9);
  rep_->landmark3d_direct_median_mm = median(direct);
  say(cv::format("  3-D landmarks vs truth over %d points: median %.3f mm (rigidly aligned), p90 %.3f mm, direct %.3f mm",
                 rep_->landmark3d_points, rep_->landmark3d_median_mm, rep_->landmark3d_p90_mm,
                 rep_->landmark3d_direct_median_mm));
  return Status::success();
}

// --- figures ------------------------------------------------------------------------------------------

void Exporter::make_figures() {
  auto& figs = rep_->figures;
  figs["variance_curves"] = plot_cumulative_variance(
      {{"texture space (PCA)", rep_->texture_cumulative}, {"3-D PDM", rep_->pdm_cumulative}},
      {rep_->texture_components, rep_->pdm_modes}, opt_.variance_kept);
  for (int v = 0; v < 2; ++v) {
    std::vector<cv::Mat> tiles;
    std::vector<std::string> labels;
    for (size_t p = 0; p < subject_.prototypes[static_cast<size_t>(v)].size(); ++p) {
      cv::Mat t;
      cv::resize(subject_.prototypes[static_cast<size_t>(v)][p], t, cv::Size(128, 96), 0, 0, cv::INTER_AREA);
      tiles.push_back(t);
      labels.push_back((p == 0 ? "ref " : "") + std::string("#") + std::to_string(proto_frames_[p]));
    }
    figs[v == 0 ? "prototypes_frontal" : "prototypes_half_profile"] = contact_sheet(tiles, 8, labels);
  }
  // Fig. 1: masks of the non-rigid (red) and rigid (green) parts over the reference frame.
  if (!subject_.reference_frames[0].empty()) {
    cv::Mat fig = subject_.reference_frames[0].clone();
    cv::Mat red(fig.size(), CV_8UC3, cv::Scalar(40, 40, 230)), green(fig.size(), CV_8UC3, cv::Scalar(40, 200, 40));
    cv::Mat blend;
    cv::addWeighted(fig, 0.6, red, 0.4, 0, blend);
    blend.copyTo(fig, masks_.non_rigid);
    cv::addWeighted(subject_.reference_frames[0], 0.75, green, 0.25, 0, blend);
    blend.copyTo(fig, masks_.rigid);
    figs["masks"] = fig;
  }
  // PDM modes at -2, 0, +2 standard deviations, drawn in the frontal layout.
  const LayoutGeometry& lay = subject_.layouts[0];
  std::vector<cv::Mat> tiles;
  std::vector<std::string> labels;
  for (int k = 0; k < std::min(4, pdm_.mode_count()); ++k)
    for (double sd : {-2.0, 0.0, 2.0}) {
      cv::Mat tile(lay.size, CV_8UC3, cv::Scalar(255, 255, 255));
      Eigen::VectorXd s = Eigen::VectorXd::Zero(pdm_.mode_count());
      s[k] = sd;
      std::vector<cv::Point2d> px = fitter_->project_vertices(0, {}, s);
      for (auto& p : px) p = (p - lay.origin_px) / lay.scale;
      for (const auto& t : topo_.triangles)
        for (int e = 0; e < 3; ++e)
          cv::line(tile, px[t[static_cast<size_t>(e)]] * 4, px[t[static_cast<size_t>((e + 1) % 3)]] * 4,
                   sd == 0 ? cv::Scalar(90, 90, 90) : cv::Scalar(200, 80, 20), 1, cv::LINE_AA, 2);
      tiles.push_back(tile);
      labels.push_back(cv::format("mode %d: %+.0f sd", k + 1, sd));
    }
  figs["pdm_modes"] = contact_sheet(tiles, 3, labels);
  // Fitted (texture blend in the layout) vs observed (the frame warped to the layout) for a few
  // training frames spread over the corpus.
  tiles.clear();
  labels.clear();
  const size_t n = train_frames_.size();
  for (int q = 0; q < 4 && n > 0; ++q) {
    const uint32_t f = train_frames_[std::min(n - 1, static_cast<size_t>((q + 0.5) * static_cast<double>(n) / 4))];
    const FrameParams& p = params_.at(f);
    cv::Mat img;
    if (!load_image(f, 0, &img).ok()) continue;
    const cv::Mat observed = warp_to_layout(lay, img, fitter_->project_vertices(0, p.shape.pose, p.shape.s));
    cv::Mat fitted = cv::Mat::zeros(lay.size, CV_32FC3);
    for (int i = 0; i < p.t.size(); ++i) {
      cv::Mat f32;
      subject_.prototypes[0][static_cast<size_t>(i)].convertTo(f32, CV_32FC3);
      fitted += p.t[i] * f32;
    }
    fitted.convertTo(fitted, CV_8UC3);
    tiles.push_back(observed);
    labels.push_back("observed #" + std::to_string(f));
    tiles.push_back(fitted);
    labels.push_back(cv::format("fitted (tex RMS %.1f)", p.texture_rms));
  }
  figs["fitted_vs_observed"] = contact_sheet(tiles, 2, labels);
}

}  // namespace

Status check_outputs(const ExportOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path out(options.output_path);
  if (fs::is_directory(out, ec) || options.output_path.back() == '/')
    return Status::error("options", options.output_path + " is a folder; -o names the asset file (e.g. " +
                                        (out / "subject.glb").string() + ")");
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec))
    return Status::error("options", "the folder " + parent.string() + " of -o " + options.output_path +
                                        " does not exist (create it first)");
  // The asset is written to a temporary file beside it and renamed: the folder must take new files.
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    return Status::error("options", "cannot write into the folder " + parent.string() + " of -o " +
                                        options.output_path + ": " + std::strerror(errno));
  if (!options.report_dir.empty()) {
    // The report folder is made at the end (write_report); here its nearest existing folder must
    // take new entries, so that nothing is created by an export that then fails.
    fs::path dir(options.report_dir);
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
      return Status::error("options", "--report " + options.report_dir + " exists and is not a folder");
    while (!dir.empty() && !fs::exists(dir, ec)) dir = dir.has_parent_path() && dir.parent_path() != dir ? dir.parent_path() : fs::path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec))
      return Status::error("options", "--report " + options.report_dir + ": " + dir.string() + " is not a folder");
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
      return Status::error("options", "cannot create the report folder " + options.report_dir + " in " + dir.string() +
                                          ": " + std::strerror(errno));
  }
  return Status::success();
}

Status run_export(const ExportOptions& options, ExportReport* report) {
  if (options.corpus_dir.empty()) return Status::error("options", "no corpus directory given");
  if (options.output_path.empty()) return Status::error("options", "no output path given (-o)");
  if (options.threads < 1) return Status::error("options", "threads must be >= 1");
  // Where the results go is checked before the training, not after it.
  if (Status st = check_outputs(options); !st.ok()) return st;
  ExportReport local;
  ExportReport* r = report ? report : &local;
  Exporter ex(options, r);
  return ex.run();
}

}  // namespace facet::exporter
