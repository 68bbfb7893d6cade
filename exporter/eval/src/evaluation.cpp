// facet-eval: fit, plan, synthesize and score the held-out utterances of a synthetic corpus against
// its ground truth (issue 7, docs/quality.md).
#include "facet/eval/evaluation.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "facet/avatar.hpp"
#include "facet/evaluate.hpp"
#include "facet/eval/image_metrics.h"
#include "facet/eval/layout_render.h"
#include "facet/eval/subject_fit.h"
#include "facet/eval/trajectory_baselines.h"
#include "facet/exporter/camera_model.h"
#include "facet/exporter/corpus.h"
#include "facet/exporter/landmarks.h"
#include "facet/format/gltf_io.h"
#include "facet/synthesize.hpp"
#include "facet/workspace.hpp"

namespace facet::eval {
namespace {

using exporter::Corpus;
using exporter::NovelView;
using exporter::TruthCamera;
using exporter::TruthFrame;
using exporter::Utterance;

constexpr double kPi = 3.14159265358979323846;

// One view or yaw that is scored.
struct Target {
  std::string name;
  double yaw_deg = 0;
  int capture = -1;                   // 0 or 1 for a capture view, -1 for a novel view
  exporter::ModelCamera truth;        // true camera (world -> camera), for the true landmarks
  Camera asset_camera;                // the same camera in the asset's model space (before the pose)
  std::map<uint32_t, const NovelView*> novel;   // utterance index -> its render (novel views)
};

struct FrameScore {
  bool valid = false;
  double v[5] = {0, 0, 0, 0, 0};      // mouth psnr, mouth ssim, face psnr, face ssim, landmark px
  // Squared error sums and their value counts: whole mouth region, its cavity part.
  double mouth_sse = 0, mouth_values = 0, cavity_sse = 0, cavity_values = 0;
  // The same over the mouth pixels outside the layout triangles (variants with the fitted geometry).
  bool outside_scored = false;
  double outside_sse = 0, outside_values = 0;
};

struct StripCell {
  cv::Mat truth;
  cv::Mat synth[2];                   // reconstruction, planned
};

// The close-up figure: the lips of one frame at one view, magnified without smoothing, with the
// true inner-lip polygon (the cavity) drawn over the truth, the reconstruction and their
// difference.
constexpr int kCloseupWidth = 256, kCloseupHeight = 128;

struct Closeup {
  cv::Mat truth, synth;               // BGR crops, 2:1 (but where the image's border cuts them)
  std::vector<cv::Point2d> cavity;    // the true inner lips 60-67, in crop pixels
};

// A 2:1 crop centred on the outer lips, 1.3 times as wide as they are.
cv::Rect closeup_crop(const std::array<cv::Point2d, 68>& lm, cv::Size image) {
  double x0 = lm[48].x, x1 = x0, y0 = lm[48].y, y1 = y0;
  for (int id = 48; id < 60; ++id) {
    x0 = std::min(x0, lm[static_cast<size_t>(id)].x);
    x1 = std::max(x1, lm[static_cast<size_t>(id)].x);
    y0 = std::min(y0, lm[static_cast<size_t>(id)].y);
    y1 = std::max(y1, lm[static_cast<size_t>(id)].y);
  }
  const int w = std::max(8, static_cast<int>(std::lround(1.3 * std::max(x1 - x0, 2 * (y1 - y0)))));
  const int h = w / 2;
  const cv::Rect r(static_cast<int>(std::lround(0.5 * (x0 + x1))) - w / 2, static_cast<int>(std::lround(0.5 * (y0 + y1))) - h / 2, w, h);
  return r & cv::Rect(0, 0, image.width, image.height);
}

// A crop magnified to the close-up size by nearest neighbour, the cavity outlined in green.
cv::Mat closeup_tile(const cv::Mat& crop, const std::vector<cv::Point2d>& cavity) {
  cv::Mat big;
  cv::resize(crop, big, cv::Size(kCloseupWidth, kCloseupHeight), 0, 0, cv::INTER_NEAREST);
  const double sx = static_cast<double>(kCloseupWidth) / crop.cols, sy = static_cast<double>(kCloseupHeight) / crop.rows;
  std::vector<cv::Point> poly;
  for (const cv::Point2d& p : cavity) poly.emplace_back(static_cast<int>(std::lround(p.x * sx * 16)), static_cast<int>(std::lround(p.y * sy * 16)));
  cv::polylines(big, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(0, 200, 0), 1, cv::LINE_AA, 4);
  return big;
}

// X' = Ry(yaw) Rx(pitch) Rz(roll) X + translation (the truth's head motion, corpus.h).
cv::Matx33d head_rotation(double yaw, double pitch, double roll) {
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch),
               cr = std::cos(roll), sr = std::sin(roll);
  const cv::Matx33d Ry(cy, 0, sy, 0, 1, 0, -sy, 0, cy);
  const cv::Matx33d Rx(1, 0, 0, 0, cp, -sp, 0, sp, cp);
  const cv::Matx33d Rz(cr, -sr, 0, sr, cr, 0, 0, 0, 1);
  return Ry * Rx * Rz;
}

std::array<cv::Point2d, 68> true_landmarks(const TruthFrame& tf, const exporter::ModelCamera& cam) {
  std::array<cv::Point2d, 68> out{};
  const cv::Matx33d R = head_rotation(tf.yaw_rad, tf.pitch_rad, tf.roll_rad);
  const cv::Vec3d t(tf.translation_m[0], tf.translation_m[1], tf.translation_m[2]);
  for (size_t i = 0; i < out.size() && i < tf.landmarks_m.size(); ++i) {
    const cv::Vec3d X(tf.landmarks_m[i][0], tf.landmarks_m[i][1], tf.landmarks_m[i][2]);
    out[i] = exporter::project(cam, R * X + t);
  }
  return out;
}

// A true camera expressed in the asset's model space. Camera 0 is the same physical camera in the
// truth (world -> cam0: Rt0, tt0) and in the asset (model -> cam0: Ra0, ta0), so
// X_world = Rt0^T (Ra0 X + ta0 - tt0), and the camera's Xc = R X_world + t becomes
// (R Rt0^T Ra0) X + R Rt0^T (ta0 - tt0) + t.
Camera camera_in_asset_space(const format::Camera& truth, const format::Camera& truth0, const format::Camera& asset0) {
  const cv::Matx33d R(truth.R.data()), Rt0(truth0.R.data()), Ra0(asset0.R.data());
  const cv::Vec3d t(truth.t.data()), tt0(truth0.t.data()), ta0(asset0.t.data());
  const cv::Matx33d Rn = R * Rt0.t() * Ra0;
  const cv::Vec3d tn = R * (Rt0.t() * (ta0 - tt0)) + t;
  Camera c = facet::to_camera(truth);
  for (int i = 0; i < 9; ++i) c.R[static_cast<size_t>(i)] = Rn.val[i];
  for (int i = 0; i < 3; ++i) c.t[static_cast<size_t>(i)] = tn[i];
  return c;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

template <class F>
void parallel(size_t count, uint32_t threads, F&& body) {
  std::atomic<size_t> next{0};
  auto worker = [&](uint32_t id) {
    for (size_t i = next++; i < count; i = next++) body(id, i);
  };
  const uint32_t n = std::max<uint32_t>(1, std::min<uint32_t>(threads, static_cast<uint32_t>(std::max<size_t>(1, count))));
  std::vector<std::thread> pool;
  for (uint32_t t = 1; t < n; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool) th.join();
}

cv::Rect strip_crop(const cv::Mat& mouth_mask, cv::Size image) {
  const cv::Rect b = mask_bounds(mouth_mask, 0.0);
  if (b.area() == 0) return cv::Rect(0, 0, image.width, image.height);
  const double w = 2.0 * b.width, h = 0.75 * w;
  const double cx = b.x + b.width / 2.0, cy = b.y + b.height / 2.0;
  cv::Rect r(static_cast<int>(std::lround(cx - w / 2)), static_cast<int>(std::lround(cy - h / 2)),
             static_cast<int>(std::lround(w)), static_cast<int>(std::lround(h)));
  return r & cv::Rect(0, 0, image.width, image.height);
}

cv::Mat bgr_of(const cv::Mat& rgb) {
  cv::Mat out;
  cv::cvtColor(rgb, out, cv::COLOR_RGB2BGR);
  return out;
}

nlohmann::json json_num(double v) {
  if (!std::isfinite(v)) return nullptr;
  return std::round(v * 10000.0) / 10000.0;
}

// One utterance's first `modes` shape coefficients over time, in standard deviations (`scale`),
// one panel each: the named tracks as curves (BGR colours), the phonemes along the bottom.
struct Curve {
  const ParameterTrack* track;
  cv::Scalar colour;
  std::string name;
};
cv::Mat trajectory_figure(const std::vector<Curve>& curves, const std::vector<TimedPhoneme>& phones, double rate,
                          const std::vector<double>& scale, uint32_t modes) {
  const int W = 960, panel = 170, top = 28, left = 54, right = 12, bottom = 40;
  const uint32_t F = curves.front().track->frames;
  cv::Mat img(top + static_cast<int>(modes) * panel + bottom, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double x_per_frame = (W - left - right) / std::max(1.0, static_cast<double>(F - 1));
  const auto px = [&](double frame) { return left + static_cast<int>(std::lround(frame * x_per_frame)); };
  // Legend.
  int lx = left;
  for (const Curve& c : curves) {
    cv::line(img, {lx, 14}, {lx + 24, 14}, c.colour, 2, cv::LINE_AA);
    cv::putText(img, c.name, {lx + 30, 19}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    lx += 40 + 9 * static_cast<int>(c.name.size());
  }
  for (uint32_t k = 0; k < modes; ++k) {
    const int y0 = top + static_cast<int>(k) * panel;
    double lo = 1e30, hi = -1e30;
    for (const Curve& c : curves)
      for (uint32_t f = 0; f < F && f < c.track->frames; ++f) {
        const double v = c.track->row(f)[k] / scale[k];
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
    if (!(hi > lo)) hi = lo + 1;
    const double pad = 0.08 * (hi - lo);
    lo -= pad, hi += pad;
    const auto py = [&](double v) { return y0 + 8 + static_cast<int>(std::lround((hi - v) / (hi - lo) * (panel - 20))); };
    cv::rectangle(img, {left, y0 + 8}, {W - right, y0 + panel - 12}, cv::Scalar(200, 200, 200), 1);
    if (lo < 0 && hi > 0) cv::line(img, {left, py(0)}, {W - right, py(0)}, cv::Scalar(225, 225, 225), 1);
    for (const TimedPhoneme& p : phones) {
      const int x = px(p.start_s * rate);
      if (x > left && x < W - right) cv::line(img, {x, y0 + 8}, {x, y0 + panel - 12}, cv::Scalar(238, 238, 238), 1);
    }
    cv::putText(img, "mode " + std::to_string(k) + " (sd)", {6, y0 + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
    for (const Curve& c : curves) {
      std::vector<cv::Point> pts;
      for (uint32_t f = 0; f < F && f < c.track->frames; ++f) pts.push_back({px(f), py(c.track->row(f)[k] / scale[k])});
      cv::polylines(img, pts, false, c.colour, c.name == "fitted" ? 2 : 1, cv::LINE_AA);
    }
  }
  // Phoneme symbols, alternating rows so that short ones do not overlap.
  const int yb = top + static_cast<int>(modes) * panel;
  for (size_t i = 0; i < phones.size(); ++i) {
    const int x = px(0.5 * (phones[i].start_s + phones[i].end_s) * rate);
    if (x < left || x > W - right) continue;
    cv::putText(img, phones[i].symbol, {x - 6, yb + 12 + 14 * static_cast<int>(i % 2)}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace

const char* variant_name(Variant v) {
  switch (v) {
    case Variant::kReconstruction: return "reconstruction";
    case Variant::kPlanned: return "planned";
    case Variant::kStepBaseline: return "step_baseline";
    case Variant::kLinearBaseline: return "linear_baseline";
    case Variant::kTrueTexture: return "true_texture_reference";
    case Variant::kFittedBlendReference: return "fitted_blend_reference";
  }
  return "?";
}

bool EvalReport::all_met() const {
  for (const TargetCheck& c : checks)
    if (!c.met) return false;
  return !checks.empty();
}

bool run_evaluation(const EvalOptions& opt, EvalReport* rep, std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  auto say = [&](const std::string& m) {
    if (opt.progress) opt.progress(m);
  };
  *rep = EvalReport{};
  cv::setNumThreads(1);   // the work is parallel over frames already; no nested OpenCV pools
  rep->subject = opt.subject_path;
  rep->corpus = opt.corpus_dir;
  rep->mirror_far_side = opt.mirror_far_side;
  if (opt.held_out == 0) return fail("--held-out must be at least 1");

  // --- inputs -----------------------------------------------------------------------------------
  format::Asset asset;
  format::Error fe = format::read_glb_file(opt.subject_path, &asset);
  if (!fe.ok()) return fail(opt.subject_path + ": " + fe.to_string());
  Avatar avatar;
  const Error ae = Avatar::create(asset, &avatar);
  if (!ae.ok()) return fail(opt.subject_path + ": " + ae.message);
  if (opt.planner == Planner::kDominance && !avatar.has_dominance_model())
    return fail(opt.subject_path + ": --planner dominance, but the subject has no dominance model");
  rep->planner = opt.planner == Planner::kGaussian || !avatar.has_dominance_model() ? "gaussian" : "dominance";
  rep->shape_texture = opt.shape_texture && avatar.has_shape_texture();
  Corpus corpus;
  fe = Corpus::open(opt.corpus_dir, &corpus);
  if (!fe.ok()) return fail(opt.corpus_dir + ": " + fe.to_string());
  if (!corpus.has_truth()) return fail(opt.corpus_dir + ": the corpus has no truth/ folder (facet-eval needs a synthetic subject)");
  const std::vector<Utterance>& utts = corpus.utterances();
  if (opt.held_out >= utts.size())
    return fail("--held-out " + std::to_string(opt.held_out) + " is not smaller than the corpus's " +
                std::to_string(utts.size()) + " utterances");
  if (std::abs(avatar.frame_rate_hz() - corpus.manifest().frame_rate_hz) > 1e-3)
    rep->warnings.push_back("the subject's frame rate differs from the corpus's");
  // A subject is scored against the recordings it was trained from: the capture cameras' image
  // sizes must be the corpus views' (another corpus scores a few dB, validly but meaninglessly).
  for (uint32_t v = 0; v < 2; ++v) {
    const Camera cam = avatar.capture_camera(v);
    const exporter::CorpusView& cv_ = corpus.manifest().views[v];
    if (cam.width_px != cv_.width_px || cam.height_px != cv_.height_px)
      return fail(opt.subject_path + " was trained on " + std::to_string(cam.width_px) + "x" + std::to_string(cam.height_px) +
                  " frames in view " + std::to_string(v) + ", the corpus " + opt.corpus_dir + " has " +
                  std::to_string(cv_.width_px) + "x" + std::to_string(cv_.height_px) + ": not the subject's corpus");
  }
  std::array<TruthCamera, 2> truth_cams;
  fe = corpus.load_truth_cameras(&truth_cams);
  if (!fe.ok()) return fail(opt.corpus_dir + ": " + fe.to_string());
  std::vector<TruthFrame> truth_frames;
  fe = corpus.load_truth_frames(&truth_frames);
  if (!fe.ok()) return fail(opt.corpus_dir + ": " + fe.to_string());
  std::map<uint32_t, const TruthFrame*> truth_of;
  for (const TruthFrame& tf : truth_frames) truth_of[tf.frame] = &tf;
  std::vector<NovelView> novel;
  fe = corpus.load_novel_views(&novel);
  if (!fe.ok()) return fail(opt.corpus_dir + ": " + fe.to_string());

  std::vector<uint32_t> held;   // utterance indices
  for (size_t u = utts.size() - opt.held_out; u < utts.size(); ++u) {
    held.push_back(static_cast<uint32_t>(u));
    rep->held_out_ids.push_back(utts[u].id);
  }
  for (uint32_t u : held)
    for (uint32_t f = utts[u].first_frame; f <= utts[u].last_frame; ++f)
      if (!truth_of.count(f)) return fail(opt.corpus_dir + ": truth/frames.csv has no row for frame " + std::to_string(f));

  // The shape fit as the exporter weighed it (prior, Huber threshold): from the landmarks' noise on
  // the training frames (every utterance but the held-out ones), measured the same way.
  {
    std::vector<std::array<exporter::ViewLandmarks, 2>> train_lm;
    for (size_t u = 0; u + opt.held_out < utts.size(); ++u)
      for (uint32_t f = utts[u].first_frame; f <= utts[u].last_frame; ++f) {
        std::array<exporter::ViewLandmarks, 2> pair;
        for (uint32_t v = 0; v < 2; ++v) {
          if (!corpus.has_landmarks(f, v)) continue;
          exporter::FrameLandmarks fl;
          fe = corpus.load_landmarks(f, v, &fl);
          if (!fe.ok()) return fail(opt.corpus_dir + ": " + fe.to_string());
          pair[v] = view_landmarks(fl);
        }
        train_lm.push_back(pair);
      }
    rep->landmark_noise_px = landmark_noise_px(asset, train_lm);
  }
  SubjectFitter fitter;
  std::string err;
  if (!SubjectFitter::create(asset, avatar, &fitter, &err, rep->landmark_noise_px))
    return fail(opt.subject_path + ": " + err);
  rep->fit_prior_weight_px = fitter.shape_model().prior_weight;
  rep->fit_huber_px = fitter.shape_model().huber_px;

  // --- targets: the two capture views and every novel yaw rendered for a held-out utterance ---------
  std::vector<Target> targets;
  for (int v = 0; v < 2; ++v) {
    Target t;
    t.name = v == 0 ? "view1" : "view2";
    t.yaw_deg = truth_cams[static_cast<size_t>(v)].yaw_deg;
    t.capture = v;
    t.truth = model_camera(truth_cams[static_cast<size_t>(v)].camera);
    t.asset_camera = avatar.capture_camera(static_cast<uint32_t>(v));
    targets.push_back(t);
  }
  {
    std::map<std::string, size_t> by_name;
    std::vector<Target> novel_targets;
    for (const NovelView& nv : novel) {
      auto it = std::find(rep->held_out_ids.begin(), rep->held_out_ids.end(), nv.utterance_id);
      if (it == rep->held_out_ids.end()) continue;
      const uint32_t u = held[static_cast<size_t>(it - rep->held_out_ids.begin())];
      if (!by_name.count(nv.camera.name)) {
        Target t;
        t.name = "yaw" + std::to_string(static_cast<int>(std::lround(nv.camera.yaw_deg)));
        t.yaw_deg = nv.camera.yaw_deg;
        t.truth = model_camera(nv.camera.camera);
        t.asset_camera = camera_in_asset_space(nv.camera.camera, truth_cams[0].camera, asset.cameras[0]);
        by_name[nv.camera.name] = novel_targets.size();
        novel_targets.push_back(t);
      }
      novel_targets[by_name[nv.camera.name]].novel[u] = &nv;
    }
    std::sort(novel_targets.begin(), novel_targets.end(), [](const Target& a, const Target& b) { return a.yaw_deg < b.yaw_deg; });
    for (Target& t : novel_targets) targets.push_back(std::move(t));
  }
  if (targets.size() == 2) rep->warnings.push_back("no novel-view renders for the held-out utterances (truth/novel_views.tsv)");
  say("facet-eval: " + std::to_string(held.size()) + " held-out utterances, " + std::to_string(targets.size()) +
      " views and yaws");

  // --- step 1: fit every frame of the held-out utterances ---------------------------------------------
  struct Item {
    uint32_t utt = 0, frame = 0, index = 0;   // utterance slot in `held`, corpus frame, frame in utterance
  };
  std::vector<Item> all_frames;
  for (size_t h = 0; h < held.size(); ++h) {
    const Utterance& u = utts[held[h]];
    for (uint32_t f = u.first_frame; f <= u.last_frame; ++f)
      all_frames.push_back({static_cast<uint32_t>(h), f, f - u.first_frame});
  }
  rep->frames = static_cast<uint32_t>(all_frames.size());
  std::vector<FrameFit> fits(all_frames.size());
  std::vector<uint8_t> fit_ok(all_frames.size(), 0);
  std::vector<std::string> fit_errors(all_frames.size());
  std::atomic<size_t> done{0}, without_landmarks{0};
  parallel(all_frames.size(), opt.threads, [&](uint32_t, size_t i) {
    const uint32_t f = all_frames[i].frame;
    exporter::FrameLandmarks lm[2];
    cv::Mat rgb[2];
    for (uint32_t v = 0; v < 2; ++v) {
      cv::Mat bgr;
      format::Error e = corpus.load_image(f, v, &bgr);
      if (!e.ok()) {
        fit_errors[i] = e.to_string();
        return;
      }
      cv::cvtColor(bgr, rgb[v], cv::COLOR_BGR2RGB);
      if (!corpus.has_landmarks(f, v)) ++without_landmarks;
      if (corpus.has_landmarks(f, v)) {
        e = corpus.load_landmarks(f, v, &lm[v]);
        if (!e.ok()) {
          fit_errors[i] = e.to_string();
          return;
        }
      }
    }
    std::string fit_err;
    if (fitter.fit(lm[0], lm[1], rgb[0], rgb[1], &fits[i], &fit_err))
      fit_ok[i] = 1;
    else
      fit_errors[i] = fit_err;
    const size_t d = ++done;
    if (d % 50 == 0 || d == all_frames.size()) say("  fitted " + std::to_string(d) + "/" + std::to_string(all_frames.size()) + " frames");
  });
  {
    long failed = 0;
    for (size_t i = 0; i < all_frames.size(); ++i) {
      if (fit_ok[i]) continue;
      ++failed;
      if (failed == 1) rep->warnings.push_back("frame " + std::to_string(all_frames[i].frame) + ": " + fit_errors[i]);
      // Fall back to the nearest fitted frame of the same utterance.
      for (size_t d = 1; d < all_frames.size(); ++d) {
        for (long j : {static_cast<long>(i) - static_cast<long>(d), static_cast<long>(i + d)}) {
          if (j < 0 || j >= static_cast<long>(all_frames.size())) continue;
          if (fit_ok[static_cast<size_t>(j)] && all_frames[static_cast<size_t>(j)].utt == all_frames[i].utt) {
            fits[i] = fits[static_cast<size_t>(j)];
            d = all_frames.size();
            break;
          }
        }
      }
      if (fits[i].parameters.empty()) return fail("frame " + std::to_string(all_frames[i].frame) + ": " + fit_errors[i]);
    }
    if (failed > 0)
      rep->warnings.push_back(std::to_string(failed) + " frames could not be fitted and took their nearest neighbour's fit");
    if (without_landmarks > 0)
      rep->warnings.push_back(std::to_string(without_landmarks.load()) +
                              " held-out frame view(s) have no landmarks (.pts) and were fitted without them");
    std::vector<double> lm_rms, tex_rms;
    for (size_t i = 0; i < fits.size(); ++i)
      if (fit_ok[i]) {
        lm_rms.push_back(fits[i].landmark_rms_px);
        tex_rms.push_back(fits[i].texture_rms);
      }
    rep->fit_landmark_rms_median_px = median(lm_rms);
    rep->fit_texture_rms_median = median(tex_rms);
  }

  // --- step 2: trajectories ---------------------------------------------------------------------------
  const uint32_t K = avatar.shape_mode_count(), D = avatar.parameter_count();
  std::vector<std::array<ParameterTrack, kTrajectoryVariantCount>> tracks(held.size());
  {
    size_t i = 0;
    for (size_t h = 0; h < held.size(); ++h) {
      const Utterance& u = utts[held[h]];
      const uint32_t F = u.frame_count();
      std::vector<TimedPhoneme> phones;
      fe = corpus.load_alignment(u, &phones);
      if (!fe.ok()) return fail(opt.corpus_dir + ": " + fe.to_string());
      ParameterTrack& fitted = tracks[h][static_cast<int>(Variant::kReconstruction)];
      fitted.resize(F, D);
      for (uint32_t k = 0; k < F; ++k, ++i)
        std::copy(fits[i].parameters.begin(), fits[i].parameters.end(), fitted.row(k));
      if (!plan_track(avatar, phones, F, &tracks[h][static_cast<int>(Variant::kPlanned)], &err, opt.planner,
                      opt.shape_texture))
        return fail("utterance " + u.id + ": " + err);
      step_baseline(avatar, phones, F, &tracks[h][static_cast<int>(Variant::kStepBaseline)]);
      linear_baseline(avatar, phones, F, &tracks[h][static_cast<int>(Variant::kLinearBaseline)]);
    }
    const std::vector<double> scale = model_scale(avatar);
    std::array<ParameterTrack, kTrajectoryVariantCount> all;
    for (int v = 0; v < kTrajectoryVariantCount; ++v) {
      all[static_cast<size_t>(v)].dims = D;
      for (auto& t : tracks) {
        all[static_cast<size_t>(v)].values.insert(all[static_cast<size_t>(v)].values.end(), t[static_cast<size_t>(v)].values.begin(),
                                                  t[static_cast<size_t>(v)].values.end());
        all[static_cast<size_t>(v)].frames += t[static_cast<size_t>(v)].frames;
      }
    }
    for (size_t h = 0; h < held.size(); ++h) {
      UtteranceScores us;
      us.id = utts[held[h]].id;
      us.frames = tracks[h][0].frames;
      for (int v = 0; v < kTrajectoryVariantCount; ++v) {
        const TrackError e = track_error(tracks[h][static_cast<size_t>(v)], tracks[h][0], K, scale);
        us.variants[v] = {e.rmse, e.shape_rmse, e.texture_rmse};
      }
      rep->utterances.push_back(us);
    }
    for (int v = 0; v < kTrajectoryVariantCount; ++v) {
      const ParameterTrack& tr = all[static_cast<size_t>(v)];
      const TrackError e = track_error(tr, all[0], K, scale);
      double eff = 0;
      for (uint32_t i = 0; i < tr.frames; ++i) {
        double sum = 0, sq = 0;
        for (uint32_t d = K; d < D; ++d) sum += std::max(0.0f, tr.row(i)[d]);
        for (uint32_t d = K; d < D && sum > 0; ++d) {
          const double w = std::max(0.0f, tr.row(i)[d]) / sum;
          sq += w * w;
        }
        eff += sq > 0 ? 1.0 / sq : 1.0;
      }
      rep->trajectory[v] = {e.rmse, e.shape_rmse, e.texture_rmse, tr.frames ? eff / tr.frames : 0.0};
    }
  }

  // --- step 3: synthesize and score ---------------------------------------------------------------------
  const uint32_t step = std::max<uint32_t>(1, opt.frame_step);
  std::vector<size_t> scored;   // indices into all_frames
  for (size_t i = 0; i < all_frames.size(); ++i)
    if (all_frames[i].index % step == 0) scored.push_back(i);
  rep->scored_frames = static_cast<uint32_t>(scored.size());
  // Strip columns: evenly spaced scored frames of the first held-out utterance.
  std::vector<size_t> strip_items;   // positions in `scored`
  {
    std::vector<size_t> first;
    for (size_t s = 0; s < scored.size(); ++s)
      if (all_frames[scored[s]].utt == 0) first.push_back(s);
    const size_t n = std::min<size_t>(opt.strip_frames, first.size());
    for (size_t c = 0; c < n; ++c) strip_items.push_back(first[(2 * c + 1) * first.size() / (2 * n)]);
  }
  const bool strips = !opt.figures_dir.empty() && !strip_items.empty();
  std::vector<std::vector<StripCell>> cells(targets.size(), std::vector<StripCell>(strip_items.size()));
  std::vector<Closeup> closeups(targets.size());
  std::vector<FrameScore> scores(scored.size() * targets.size() * kVariantCount);
  std::vector<double> coverage(scored.size() * targets.size(), std::numeric_limits<double>::quiet_NaN());
  rep->mesh_triangles = avatar.triangle_count();
  for (uint32_t v = 0; v < 2; ++v) rep->layout_triangles[v] = avatar.layout(v).triangle_count;
  std::vector<double> truth_check_sum(scored.size(), 0.0);
  std::vector<long> truth_check_n(scored.size(), 0);
  std::vector<std::string> synth_errors(scored.size());
  std::vector<Workspace> workspaces;
  for (uint32_t t = 0; t < std::max<uint32_t>(1, opt.threads); ++t) workspaces.emplace_back(avatar);
  std::vector<int32_t> mouth_vertex_landmark(avatar.vertex_count(), -1);
  for (size_t v = 0; v < asset.shape.landmark_ids.size() && v < mouth_vertex_landmark.size(); ++v) {
    const int id = asset.shape.landmark_ids[v];
    if (id >= 48 && id < 68) mouth_vertex_landmark[v] = id;
  }
  std::array<std::vector<cv::Mat>, 2> prototypes;
  std::array<cv::Mat, 2> masks;
  std::array<std::vector<std::array<uint32_t, 3>>, 2> layout_tris;
  for (uint32_t v = 0; v < 2; ++v) {
    for (uint32_t p = 0; p < avatar.prototype_count(); ++p) {
      const ImageView iv = avatar.prototype_image(v, p);
      prototypes[v].push_back(cv::Mat(static_cast<int>(iv.height_px), static_cast<int>(iv.width_px), CV_8UC3,
                                      const_cast<uint8_t*>(iv.pixels)));
    }
    const ImageView mv = avatar.mask_image(v);
    masks[v] = cv::Mat(static_cast<int>(mv.height_px), static_cast<int>(mv.width_px), CV_8UC1, const_cast<uint8_t*>(mv.pixels));
    const Span<const uint32_t> tri = avatar.layout_triangles(v);
    for (size_t k = 0; k + 2 < tri.size; k += 3) layout_tris[v].push_back({tri[k], tri[k + 1], tri[k + 2]});
  }
  done = 0;
  parallel(scored.size(), opt.threads, [&](uint32_t worker, size_t s) {
    const Item& it = all_frames[scored[s]];
    const FrameFit& fit = fits[scored[s]];
    const TruthFrame& tf = *truth_of.at(it.frame);
    const auto strip_col = std::find(strip_items.begin(), strip_items.end(), s);
    std::vector<uint8_t> pixels;
    std::vector<float> screen(2 * static_cast<size_t>(avatar.vertex_count()));
    std::vector<float> cam_xyz(3 * static_cast<size_t>(avatar.vertex_count()));
    std::vector<float> depth(avatar.vertex_count());
    // Stage references: the true frames of both views in their layouts, and the fitted blend.
    std::array<cv::Mat, 2> true_layout, blend_layout;
    for (uint32_t v = 0; v < 2; ++v) {
      cv::Mat bgr, rgb;
      if (corpus.load_image(it.frame, v, &bgr).ok()) {
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        true_layout[v] = fitter.frame_to_layout(v, fit, rgb);
      }
      blend_layout[v] = blend_layouts(prototypes[v], fit.parameters.data() + K);
    }
    for (size_t ti = 0; ti < targets.size(); ++ti) {
      const Target& tg = targets[ti];
      cv::Mat truth_bgr;
      if (tg.capture >= 0) {
        const format::Error e = corpus.load_image(it.frame, static_cast<uint32_t>(tg.capture), &truth_bgr);
        if (!e.ok()) {
          synth_errors[s] = e.to_string();
          continue;
        }
      } else {
        auto nv = tg.novel.find(held[it.utt]);
        if (nv == tg.novel.end() || it.frame < nv->second->first_frame || it.frame > nv->second->last_frame) continue;
        const std::string p = corpus.novel_image_path(*nv->second, it.frame);
        truth_bgr = cv::imread(p, cv::IMREAD_COLOR);
        if (truth_bgr.empty()) {
          synth_errors[s] = p + ": cannot read the novel-view frame";
          continue;
        }
      }
      cv::Mat truth_rgb;
      cv::cvtColor(truth_bgr, truth_rgb, cv::COLOR_BGR2RGB);
      const std::array<cv::Point2d, 68> lm = true_landmarks(tf, tg.truth);
      if (tg.capture >= 0 && corpus.has_landmarks(it.frame, static_cast<uint32_t>(tg.capture))) {
        exporter::FrameLandmarks pts;
        if (corpus.load_landmarks(it.frame, static_cast<uint32_t>(tg.capture), &pts).ok())
          for (int id = 48; id < 68; ++id)
            if (pts.points[static_cast<size_t>(id)].visible) {
              truth_check_sum[s] += cv::norm(lm[static_cast<size_t>(id)] - cv::Point2d(pts.points[static_cast<size_t>(id)].x_px,
                                                                                      pts.points[static_cast<size_t>(id)].y_px));
              ++truth_check_n[s];
            }
      }
      const cv::Mat mouth = mouth_region_mask(truth_rgb.size(), lm);
      const cv::Mat face = face_region_mask(truth_rgb.size(), lm);
      cv::Mat cavity;
      cv::bitwise_and(cavity_region_mask(truth_rgb.size(), lm), mouth, cavity);
      const auto add_errors = [&](FrameScore& fs, const cv::Mat& img) {
        masked_squared_error(truth_rgb, img, mouth, &fs.mouth_sse, &fs.mouth_values);
        masked_squared_error(truth_rgb, img, cavity, &fs.cavity_sse, &fs.cavity_values);
      };
      Camera cam = posed_camera(tg.asset_camera, fit.pose);
      cam.width_px = static_cast<uint32_t>(truth_rgb.cols);
      cam.height_px = static_cast<uint32_t>(truth_rgb.rows);
      pixels.assign(3 * static_cast<size_t>(cam.width_px) * cam.height_px, 0);
      cv::Mat recon_rgb;
      for (int v = 0; v < kVariantCount; ++v) {
        if (v >= kTrajectoryVariantCount) {
          // Stage references, drawn with the fitted geometry over the true frame (so only the
          // non-rigid part differs): rho-mix of the two views as the SDK does (eq. 14).
          const std::array<cv::Mat, 2>& lay = v == static_cast<int>(Variant::kTrueTexture) ? true_layout : blend_layout;
          if (lay[0].empty() || lay[1].empty()) continue;
          EvaluateJob ev;
          ev.avatar = &avatar;
          ev.shape = Span<const float>(fit.parameters.data(), K);
          ev.texture = Span<const float>(fit.parameters.data() + K, D - K);
          ev.camera = cam;
          ev.workspace = workspaces[worker].bytes();
          ev.screen_vertices = Span<float>(screen);
          ev.camera_vertices = Span<float>(cam_xyz);
          ViewBlend vb;
          ev.view_blend = &vb;
          ev.mirror_far_side = opt.mirror_far_side;
          if (ev.Run() != Status::kOk) continue;
          for (size_t k = 0; k < depth.size(); ++k) depth[k] = cam_xyz[3 * k + 2];
          if (recon_rgb.empty()) continue;
          cv::Mat mixed = cv::Mat::zeros(truth_rgb.size(), CV_32FC3);
          cv::Mat covered = cv::Mat::zeros(truth_rgb.size(), CV_8U);
          for (uint32_t view = 0; view < 2; ++view) {
            if (vb.rho[view] <= 0) continue;
            // Painted over the SDK's reconstruction, so only the texels of the view's layout
            // triangles differ from it (the rest: rigid part, background, other triangles, alike).
            cv::Mat canvas = recon_rgb.clone();
            render_layout(lay[view], masks[view], avatar.layout_vertices(view).data, layout_tris[view], screen.data(),
                          depth.data(), 1.0, &canvas, &covered);
            cv::Mat f;
            canvas.convertTo(f, CV_32FC3);
            mixed += vb.rho[view] * f;
          }
          cv::Mat ref;
          mixed.convertTo(ref, CV_8UC3);
          cv::Mat outside;
          cv::bitwise_and(~covered, mouth, outside);
          if (v == static_cast<int>(Variant::kTrueTexture)) {
            cv::Mat inside;
            cv::bitwise_and(covered, mouth, inside);
            coverage[s * targets.size() + ti] = static_cast<double>(cv::countNonZero(inside)) / std::max(1, cv::countNonZero(mouth));
            // The reconstruction has the same geometry: its error on the same uncovered pixels.
            FrameScore& fr = scores[(s * targets.size() + ti) * kVariantCount + static_cast<size_t>(Variant::kReconstruction)];
            if (fr.valid) {
              fr.outside_scored = true;
              masked_squared_error(truth_rgb, recon_rgb, outside, &fr.outside_sse, &fr.outside_values);
            }
          }
          FrameScore& fs = scores[(s * targets.size() + ti) * kVariantCount + static_cast<size_t>(v)];
          fs.outside_scored = true;
          masked_squared_error(truth_rgb, ref, outside, &fs.outside_sse, &fs.outside_values);
          fs.v[0] = masked_psnr(truth_rgb, ref, mouth);
          fs.v[1] = masked_ssim(truth_rgb, ref, mouth);
          fs.v[2] = masked_psnr(truth_rgb, ref, face);
          fs.v[3] = masked_ssim(truth_rgb, ref, face);
          fs.v[4] = std::numeric_limits<double>::quiet_NaN();
          fs.valid = std::isfinite(fs.v[0]);
          add_errors(fs, ref);
          continue;
        }
        const ParameterTrack& tr = tracks[it.utt][static_cast<size_t>(v)];
        const float* row = tr.row(std::min(it.index, tr.frames - 1));
        SynthesizeJob job;
        job.avatar = &avatar;
        job.shape = Span<const float>(row, K);
        job.texture = Span<const float>(row + K, D - K);
        job.camera = cam;
        job.workspace = workspaces[worker].bytes();
        job.pixels = Span<uint8_t>(pixels);
        job.channels = 3;
        job.mirror_far_side = opt.mirror_far_side;
        if (job.Run() != Status::kOk) {
          synth_errors[s] = std::string("SynthesizeJob: ") + job.error;
          continue;
        }
        EvaluateJob ev;
        ev.avatar = &avatar;
        ev.shape = job.shape;
        ev.texture = job.texture;
        ev.camera = cam;
        ev.workspace = workspaces[worker].bytes();
        ev.screen_vertices = Span<float>(screen);
        ev.mirror_far_side = opt.mirror_far_side;
        ViewBlend ev_blend;
        ev.view_blend = &ev_blend;
        double lm_sum = 0;
        long lm_n = 0;
        if (ev.Run() == Status::kOk)
          for (size_t vx = 0; vx < mouth_vertex_landmark.size(); ++vx) {
            if (mouth_vertex_landmark[vx] < 0) continue;
            // A mirrored frame draws each mouth vertex where its mirror partner is.
            const int id = ev_blend.mirrored ? exporter::mirror_partner(mouth_vertex_landmark[vx]) : mouth_vertex_landmark[vx];
            lm_sum += cv::norm(cv::Point2d(screen[2 * vx], screen[2 * vx + 1]) - lm[static_cast<size_t>(id)]);
            ++lm_n;
          }
        const cv::Mat synth(static_cast<int>(cam.height_px), static_cast<int>(cam.width_px), CV_8UC3, pixels.data());
        if (v == 0) recon_rgb = synth.clone();
        FrameScore& fs = scores[(s * targets.size() + ti) * kVariantCount + static_cast<size_t>(v)];
        fs.v[0] = masked_psnr(truth_rgb, synth, mouth);
        fs.v[1] = masked_ssim(truth_rgb, synth, mouth);
        fs.v[2] = masked_psnr(truth_rgb, synth, face);
        fs.v[3] = masked_ssim(truth_rgb, synth, face);
        fs.v[4] = lm_n > 0 ? lm_sum / static_cast<double>(lm_n) : std::numeric_limits<double>::quiet_NaN();
        fs.valid = std::isfinite(fs.v[0]);
        add_errors(fs, synth);
        if (strips && strip_col != strip_items.end() && v < 2) {
          StripCell& cell = cells[ti][static_cast<size_t>(strip_col - strip_items.begin())];
          const cv::Rect crop = strip_crop(mouth, truth_rgb.size());
          if (v == 0) cell.truth = bgr_of(truth_rgb(crop));
          cell.synth[v] = bgr_of(synth(crop));
          const cv::Rect near = v == 0 && strip_col == strip_items.begin() ? closeup_crop(lm, truth_rgb.size()) : cv::Rect();
          if (near.width > 1 && near.height > 1) {
            Closeup& cu = closeups[ti];
            cu.truth = bgr_of(truth_rgb(near));
            cu.synth = bgr_of(synth(near));
            cu.cavity.clear();
            for (int id = 60; id < 68; ++id) cu.cavity.push_back(lm[static_cast<size_t>(id)] - cv::Point2d(near.x, near.y));
          }
        }
      }
    }
    const size_t d = ++done;
    if (d % 25 == 0 || d == scored.size()) say("  scored " + std::to_string(d) + "/" + std::to_string(scored.size()) + " frames");
  });
  for (const std::string& e : synth_errors)
    if (!e.empty()) {
      rep->warnings.push_back(e);
      break;
    }
  {
    double sum = 0;
    long n = 0;
    for (size_t s = 0; s < scored.size(); ++s) {
      sum += truth_check_sum[s];
      n += truth_check_n[s];
    }
    rep->truth_check_px = n > 0 ? sum / static_cast<double>(n) : -1;
    if (rep->truth_check_px > 3.0)
      rep->warnings.push_back(cv::format("the projected true landmarks lie %.2f px from the .pts landmarks on average: "
                                         "the truth cameras or head poses are read wrongly",
                                         rep->truth_check_px));
  }
  // Reduce.
  for (size_t ti = 0; ti < targets.size(); ++ti) {
    TargetScores ts;
    ts.name = targets[ti].name;
    ts.yaw_deg = targets[ti].yaw_deg;
    ts.capture_view = targets[ti].capture >= 0;
    for (int v = 0; v < kVariantCount; ++v) {
      double acc[5] = {0, 0, 0, 0, 0};
      double mouth_sse = 0, mouth_values = 0, cavity_sse = 0, cavity_values = 0;
      double outside_sse = 0, outside_values = 0, outside_mouth_sse = 0;
      long n = 0, n_lm = 0, n_outside = 0;
      for (size_t s = 0; s < scored.size(); ++s) {
        const FrameScore& fs = scores[(s * targets.size() + ti) * kVariantCount + static_cast<size_t>(v)];
        if (!fs.valid) continue;
        for (int k = 0; k < 4; ++k) acc[k] += fs.v[k];
        mouth_sse += fs.mouth_sse, mouth_values += fs.mouth_values;
        cavity_sse += fs.cavity_sse, cavity_values += fs.cavity_values;
        if (fs.outside_scored) {
          outside_sse += fs.outside_sse, outside_values += fs.outside_values, outside_mouth_sse += fs.mouth_sse;
          ++n_outside;
        }
        if (std::isfinite(fs.v[4])) {
          acc[4] += fs.v[4];
          ++n_lm;
        }
        ++n;
      }
      ImageScores& is = ts.variants[v];
      const double nan = std::numeric_limits<double>::quiet_NaN();
      is.frames = static_cast<uint32_t>(n);
      is.mouth_psnr_db = n ? acc[0] / n : nan;
      is.mouth_ssim = n ? acc[1] / n : nan;
      is.face_psnr_db = n ? acc[2] / n : nan;
      is.face_ssim = n ? acc[3] / n : nan;
      is.landmark_error_px = n_lm ? acc[4] / n_lm : nan;
      is.cavity_psnr_db = cavity_values > 0
                              ? (cavity_sse > 0 ? std::min(kMaxPsnrDb, 10 * std::log10(255.0 * 255.0 * cavity_values / cavity_sse))
                                                : kMaxPsnrDb)
                              : nan;
      is.cavity_error_share = mouth_sse > 0 ? cavity_sse / mouth_sse : nan;
      // Over the frames where it was scored; no uncovered pixel gives a share of 0 and no PSNR.
      is.outside_mesh_psnr_db =
          outside_values > 0 ? (outside_sse > 0 ? std::min(kMaxPsnrDb, 10 * std::log10(255.0 * 255.0 * outside_values / outside_sse))
                                                : kMaxPsnrDb)
                             : nan;
      is.outside_mesh_error_share = n_outside > 0 && outside_mouth_sse > 0 ? outside_sse / outside_mouth_sse : nan;
      if (v == static_cast<int>(Variant::kReconstruction))
        ts.cavity_pixel_share = mouth_values > 0 ? cavity_values / mouth_values : nan;
    }
    {
      double sum = 0;
      long n = 0;
      for (size_t s = 0; s < scored.size(); ++s)
        if (std::isfinite(coverage[s * targets.size() + ti])) sum += coverage[s * targets.size() + ti], ++n;
      ts.mouth_layout_coverage = n ? sum / n : -1;
    }
    if (ts.capture_view) {
      double sum = 0;
      long n = 0;
      for (size_t s : scored) {
        sum += fits[s].layout_psnr_db[static_cast<size_t>(targets[ti].capture)];
        ++n;
      }
      ts.layout_fit_psnr_db = n ? sum / n : -1;
    }
    rep->targets.push_back(ts);
  }
  // Strips.
  if (strips) {
    std::error_code ec;
    std::filesystem::create_directories(opt.figures_dir, ec);
    for (size_t ti = 0; ti < targets.size(); ++ti) {
      std::vector<std::vector<cv::Mat>> rows(5);
      std::vector<std::string> cols;
      for (size_t c = 0; c < strip_items.size(); ++c) {
        const StripCell& cell = cells[ti][c];
        if (cell.truth.empty() || cell.synth[0].empty() || cell.synth[1].empty()) continue;
        rows[0].push_back(cell.truth);
        rows[1].push_back(cell.synth[0]);
        rows[2].push_back(difference_image(cell.truth, cell.synth[0]));
        rows[3].push_back(cell.synth[1]);
        rows[4].push_back(difference_image(cell.truth, cell.synth[1]));
        cols.push_back("frame " + std::to_string(all_frames[scored[strip_items[c]]].frame));
      }
      if (rows[0].empty()) continue;
      const cv::Mat strip = tile_strip(rows, {"truth", "fitted", "|diff| x4", "planned", "|diff| x4"}, cols, cv::Size(112, 84));
      const std::string name = "quality-" + targets[ti].name + ".png";
      const std::string path = (std::filesystem::path(opt.figures_dir) / name).string();
      if (!cv::imwrite(path, strip, {cv::IMWRITE_PNG_COMPRESSION, 9})) return fail(path + ": cannot write the strip");
      rep->strips.push_back(name);
    }
  }
  // The close-ups of the first strip frame: truth, reconstruction, difference, at every view.
  if (strips) {
    std::vector<std::vector<cv::Mat>> rows;
    std::vector<std::string> labels;
    for (size_t ti = 0; ti < targets.size(); ++ti) {
      const Closeup& cu = closeups[ti];
      if (cu.truth.empty() || cu.synth.empty()) continue;
      rows.push_back({closeup_tile(cu.truth, cu.cavity), closeup_tile(cu.synth, cu.cavity),
                      closeup_tile(difference_image(cu.truth, cu.synth), cu.cavity)});
      labels.push_back(targets[ti].name);
    }
    if (!rows.empty()) {
      const cv::Mat fig = tile_strip(rows, labels, {"truth", "fitted", "|diff| x4"}, cv::Size(kCloseupWidth, kCloseupHeight));
      const std::string name = "quality-closeups.png";
      const std::string path = (std::filesystem::path(opt.figures_dir) / name).string();
      if (!cv::imwrite(path, fig, {cv::IMWRITE_PNG_COMPRESSION, 9})) return fail(path + ": cannot write the close-ups");
      rep->closeup_figure = name;
      rep->closeup_frame = all_frames[scored[strip_items.front()]].frame;
    }
  }
  // The first held-out utterance's trajectories (the first shape modes): fitted, planned, the
  // Gaussians' plan beside a dominance plan, and the linear baseline.
  if (!opt.figures_dir.empty() && !held.empty() && K > 0) {
    std::error_code ec;
    std::filesystem::create_directories(opt.figures_dir, ec);
    std::vector<TimedPhoneme> phones;
    fe = corpus.load_alignment(utts[held[0]], &phones);
    if (!fe.ok()) return fail(opt.corpus_dir + ": " + fe.to_string());
    ParameterTrack gaussian;
    std::vector<Curve> curves = {{&tracks[0][static_cast<int>(Variant::kReconstruction)], cv::Scalar(0, 0, 0), "fitted"},
                                 {&tracks[0][static_cast<int>(Variant::kPlanned)], cv::Scalar(40, 40, 220),
                                  "planned (" + rep->planner + ")"}};
    if (rep->planner == "dominance") {
      if (!plan_track(avatar, phones, tracks[0][0].frames, &gaussian, &err, Planner::kGaussian, opt.shape_texture))
        return fail("utterance " + utts[held[0]].id + ": " + err);
      curves.push_back({&gaussian, cv::Scalar(200, 120, 30), "planned (gaussian)"});
    }
    curves.push_back({&tracks[0][static_cast<int>(Variant::kLinearBaseline)], cv::Scalar(150, 150, 150), "linear baseline"});
    const cv::Mat fig = trajectory_figure(curves, phones, avatar.frame_rate_hz(), model_scale(avatar), std::min<uint32_t>(K, 3));
    const std::string name = "quality-trajectory.png";
    const std::string path = (std::filesystem::path(opt.figures_dir) / name).string();
    if (!cv::imwrite(path, fig, {cv::IMWRITE_PNG_COMPRESSION, 9})) return fail(path + ": cannot write the figure");
    rep->trajectory_figure = name;
  }
  check_targets(rep);
  rep->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!opt.json_path.empty()) {
    std::ofstream out(opt.json_path, std::ios::binary | std::ios::trunc);
    out << report_json(*rep) << "\n";
    if (!out) return fail(opt.json_path + ": cannot write the report");
  }
  if (!opt.markdown_path.empty()) {
    std::ofstream out(opt.markdown_path, std::ios::binary | std::ios::trunc);
    out << report_markdown(*rep, opt.markdown_image_dir, opt.command);
    if (!out) return fail(opt.markdown_path + ": cannot write the markdown");
  }
  return true;
}

void check_targets(EvalReport* rep) {
  rep->checks.clear();
  auto find = [&](const std::string& name) -> const TargetScores* {
    for (const TargetScores& t : rep->targets)
      if (t.name == name) return &t;
    return nullptr;
  };
  enum class Rule { kAtLeast, kAbove };   // value >= threshold, value > threshold
  auto add = [&](const std::string& what, double value, double threshold, Rule rule) {
    TargetCheck c;
    c.name = what;
    c.value = value;
    c.threshold = threshold;
    c.met = std::isfinite(value) && (rule == Rule::kAtLeast ? value >= threshold : value > threshold);
    rep->checks.push_back(c);
  };
  const int R = static_cast<int>(Variant::kReconstruction), P = static_cast<int>(Variant::kPlanned),
            S = static_cast<int>(Variant::kStepBaseline), L = static_cast<int>(Variant::kLinearBaseline);
  for (const char* view : {"view1", "view2"}) {
    const TargetScores* t = find(view);
    if (!t) continue;
    const std::string v = view;
    add("reconstruction " + v + " mouth PSNR >= 32 dB", t->variants[R].mouth_psnr_db, 32.0, Rule::kAtLeast);
    add("reconstruction " + v + " mouth SSIM >= 0.93", t->variants[R].mouth_ssim, 0.93, Rule::kAtLeast);
  }
  if (const TargetScores* t = find("yaw30"))
    add("reconstruction yaw30 mouth PSNR >= 28 dB", t->variants[R].mouth_psnr_db, 28.0, Rule::kAtLeast);
  for (const char* view : {"view1", "view2"}) {
    const TargetScores* t = find(view);
    if (!t) continue;
    const std::string v = view;
    add("planned " + v + " mouth PSNR >= 27 dB", t->variants[P].mouth_psnr_db, 27.0, Rule::kAtLeast);
    // Margins: planned minus baseline, must be > 0 dB.
    add("planned " + v + " mouth PSNR minus step baseline > 0 dB",
        t->variants[P].mouth_psnr_db - t->variants[S].mouth_psnr_db, 0.0, Rule::kAbove);
    add("planned " + v + " mouth PSNR minus linear baseline > 0 dB",
        t->variants[P].mouth_psnr_db - t->variants[L].mouth_psnr_db, 0.0, Rule::kAbove);
  }
  // Margins: baseline minus planned parameter RMSE, must be > 0.
  add("step baseline minus planned parameter RMSE > 0", rep->trajectory[S].rmse - rep->trajectory[P].rmse, 0.0, Rule::kAbove);
  add("linear baseline minus planned parameter RMSE > 0", rep->trajectory[L].rmse - rep->trajectory[P].rmse, 0.0, Rule::kAbove);
}

std::string report_json(const EvalReport& rep) {
  using nlohmann::json;
  json j;
  j["tool"] = "facet-eval";
  j["subject"] = rep.subject;
  j["corpus"] = rep.corpus;
  j["held_out_utterances"] = rep.held_out_ids;
  j["frames"] = rep.frames;
  j["mirror_far_side"] = rep.mirror_far_side;
  j["planner"] = rep.planner;
  j["shape_texture"] = rep.shape_texture;
  j["trajectory_figure"] = rep.trajectory_figure;
  j["closeup_figure"] = rep.closeup_figure;
  j["closeup_frame"] = rep.closeup_frame;
  j["scored_frames"] = rep.scored_frames;
  j["fit"] = {{"landmark_rms_median_px", json_num(rep.fit_landmark_rms_median_px)},
              {"landmark_noise_px", json_num(rep.landmark_noise_px)},
              {"prior_weight_px", json_num(rep.fit_prior_weight_px)},
              {"huber_px", json_num(rep.fit_huber_px)},
              {"texture_rms_median", json_num(rep.fit_texture_rms_median)},
              {"truth_check_px", json_num(rep.truth_check_px)}};
  j["mesh"] = {{"triangles", rep.mesh_triangles},
               {"layout_triangles", {rep.layout_triangles[0], rep.layout_triangles[1]}}};
  json views = json::array();
  for (const TargetScores& t : rep.targets) {
    json v;
    v["name"] = t.name;
    v["yaw_deg"] = json_num(t.yaw_deg);
    v["capture_view"] = t.capture_view;
    for (int k = 0; k < kVariantCount; ++k) {
      const ImageScores& s = t.variants[k];
      v[variant_name(static_cast<Variant>(k))] = {
          {"mouth_psnr_db", json_num(s.mouth_psnr_db)}, {"mouth_ssim", json_num(s.mouth_ssim)},
          {"face_psnr_db", json_num(s.face_psnr_db)},   {"face_ssim", json_num(s.face_ssim)},
          {"landmark_error_px", json_num(s.landmark_error_px)},
          {"cavity_psnr_db", json_num(s.cavity_psnr_db)},
          {"cavity_error_share", json_num(s.cavity_error_share)},
          {"outside_mesh_psnr_db", json_num(s.outside_mesh_psnr_db)},
          {"outside_mesh_error_share", json_num(s.outside_mesh_error_share)}, {"frames", s.frames}};
    }
    v["cavity_pixel_share"] = json_num(t.cavity_pixel_share);
    // Where the quality goes (docs/quality.md): texture space alone, then image synthesis of the
    // fitted parameters, then planning.
    json stages;
    if (t.capture_view) stages["texture_space_layout_psnr_db"] = json_num(t.layout_fit_psnr_db);
    stages["mouth_layout_coverage"] = json_num(t.mouth_layout_coverage);
    stages["true_texture_mouth_psnr_db"] = json_num(t.variants[4].mouth_psnr_db);
    stages["fitted_blend_reference_mouth_psnr_db"] = json_num(t.variants[5].mouth_psnr_db);
    stages["texture_space_loss_db"] = json_num(t.variants[4].mouth_psnr_db - t.variants[5].mouth_psnr_db);
    stages["sdk_synthesis_loss_db"] = json_num(t.variants[5].mouth_psnr_db - t.variants[0].mouth_psnr_db);
    stages["reconstruction_mouth_psnr_db"] = json_num(t.variants[0].mouth_psnr_db);
    stages["planning_loss_db"] = json_num(t.variants[0].mouth_psnr_db - t.variants[1].mouth_psnr_db);
    stages["reconstruction_landmark_error_px"] = json_num(t.variants[0].landmark_error_px);
    stages["planned_landmark_error_px"] = json_num(t.variants[1].landmark_error_px);
    v["stages"] = stages;
    views.push_back(v);
  }
  j["views"] = views;
  json traj;
  for (int k = 0; k < kTrajectoryVariantCount; ++k)
    traj[k == 0 ? "fitted" : variant_name(static_cast<Variant>(k))] = {
        {"rmse", json_num(rep.trajectory[k].rmse)},
        {"shape_rmse_sd", json_num(rep.trajectory[k].shape_rmse)},
        {"texture_rmse", json_num(rep.trajectory[k].texture_rmse)},
        {"effective_prototypes", json_num(rep.trajectory[k].effective_prototypes)}};
  traj["units"] = "rmse: each dimension divided by its standard deviation under the subject's trajectory model "
                  "(the mixture of its class Gaussians); "
                  "shape_rmse_sd: PDM standard deviations; texture_rmse: raw weights";
  json per = json::array();
  for (const UtteranceScores& u : rep.utterances) {
    json e{{"id", u.id}, {"frames", u.frames}};
    for (int k = 1; k < kTrajectoryVariantCount; ++k) e[std::string(variant_name(static_cast<Variant>(k))) + "_rmse"] = json_num(u.variants[k].rmse);
    per.push_back(e);
  }
  traj["utterances"] = per;
  j["trajectory"] = traj;
  json checks = json::array();
  for (const TargetCheck& c : rep.checks)
    checks.push_back({{"target", c.name}, {"value", json_num(c.value)}, {"threshold", json_num(c.threshold)}, {"met", c.met}});
  j["targets"] = checks;
  j["all_targets_met"] = rep.all_met();
  j["strips"] = rep.strips;
  j["warnings"] = rep.warnings;
  j["seconds"] = json_num(rep.seconds);
  return j.dump(2);
}

}  // namespace facet::eval
