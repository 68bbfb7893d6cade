// Planned trajectory sampling, the step and linear baselines, and their RMSE (docs/quality.md).
#include "facet/eval/trajectory_baselines.h"

#include <algorithm>
#include <cmath>

#include "facet/plan.hpp"

namespace facet::eval {
namespace {

uint32_t class_of(const Avatar& avatar, const std::string& symbol) {
  const int32_t c = avatar.phoneme_class(symbol.c_str());
  return c < 0 ? avatar.silence_class() : static_cast<uint32_t>(c);
}

// Intervals covering [0, last end): the phonemes plus silence for the lead-in and every gap.
struct Segment {
  double start_s, end_s;
  uint32_t cls;
};

std::vector<Segment> segments(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes) {
  std::vector<Segment> out;
  double t = 0;
  for (const TimedPhoneme& p : phonemes) {
    if (p.start_s > t + kAlignmentTolerance_s) out.push_back({t, p.start_s, avatar.silence_class()});
    if (p.end_s > p.start_s) out.push_back({p.start_s, p.end_s, class_of(avatar, p.symbol)});
    t = std::max(t, p.end_s);
  }
  return out;
}

void fill_mean(const Avatar& avatar, uint32_t cls, float* row) {
  const Span<const float> m = avatar.class_mean(cls);
  std::copy(m.begin(), m.end(), row);
}

}  // namespace

std::vector<uint32_t> frame_classes(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes,
                                    uint32_t frame_count) {
  std::vector<uint32_t> cls(frame_count, avatar.silence_class());
  const double rate = avatar.frame_rate_hz();
  for (uint32_t i = 0; i < frame_count; ++i) {
    const double t = i / rate;
    for (const TimedPhoneme& p : phonemes)
      if (t >= p.start_s && t < p.end_s) {
        cls[i] = class_of(avatar, p.symbol);
        break;
      }
  }
  return cls;
}

bool plan_track(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes, uint32_t frame_count,
                ParameterTrack* out, std::string* error, Planner planner, bool shape_texture) {
  Trajectory traj;
  PlanOptions po;
  po.planner = planner;
  po.shape_texture = shape_texture;
  const Error e = plan_trajectory(avatar, phonemes, po, &traj);
  if (!e.ok()) {
    if (error) *error = std::string(status_name(e.status)) + ": " + e.message;
    return false;
  }
  out->resize(frame_count, avatar.parameter_count());
  const double rate = avatar.frame_rate_hz();
  for (uint32_t i = 0; i < frame_count; ++i) {
    const Status s = traj.sample(i / rate, Span<float>(out->row(i), out->dims));
    if (s != Status::kOk) {
      if (error) *error = std::string("Trajectory::sample: ") + status_name(s);
      return false;
    }
  }
  return true;
}

void step_baseline(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes, uint32_t frame_count,
                   ParameterTrack* out) {
  out->resize(frame_count, avatar.parameter_count());
  const std::vector<uint32_t> cls = frame_classes(avatar, phonemes, frame_count);
  for (uint32_t i = 0; i < frame_count; ++i) fill_mean(avatar, cls[i], out->row(i));
}

void linear_baseline(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes, uint32_t frame_count,
                     ParameterTrack* out) {
  const uint32_t D = avatar.parameter_count();
  out->resize(frame_count, D);
  const std::vector<Segment> segs = segments(avatar, phonemes);
  if (segs.empty()) {
    for (uint32_t i = 0; i < frame_count; ++i) fill_mean(avatar, avatar.silence_class(), out->row(i));
    return;
  }
  const double rate = avatar.frame_rate_hz();
  for (uint32_t i = 0; i < frame_count; ++i) {
    const double t = i / rate;
    // The last centre at or before t.
    size_t k = 0;
    while (k + 1 < segs.size() && 0.5 * (segs[k + 1].start_s + segs[k + 1].end_s) <= t) ++k;
    const double c0 = 0.5 * (segs[k].start_s + segs[k].end_s);
    if (t <= c0 || k + 1 >= segs.size()) {
      fill_mean(avatar, segs[k].cls, out->row(i));
      continue;
    }
    const double c1 = 0.5 * (segs[k + 1].start_s + segs[k + 1].end_s);
    const double w = c1 > c0 ? (t - c0) / (c1 - c0) : 1.0;
    const Span<const float> a = avatar.class_mean(segs[k].cls), b = avatar.class_mean(segs[k + 1].cls);
    float* row = out->row(i);
    for (uint32_t d = 0; d < D; ++d) row[d] = static_cast<float>((1 - w) * a[d] + w * b[d]);
  }
}

TrackError track_error(const ParameterTrack& a, const ParameterTrack& ref, uint32_t shape_modes,
                       const std::vector<double>& scale) {
  TrackError e;
  const uint32_t F = std::min(a.frames, ref.frames);
  const uint32_t D = std::min(a.dims, ref.dims);
  e.frames = F;
  if (F == 0 || D == 0) return e;
  double all = 0, sh = 0, tx = 0;
  for (uint32_t i = 0; i < F; ++i)
    for (uint32_t d = 0; d < D; ++d) {
      const double diff = static_cast<double>(a.row(i)[d]) - static_cast<double>(ref.row(i)[d]);
      const double s = d < scale.size() ? scale[d] : 1.0;
      all += (diff / s) * (diff / s);
      (d < shape_modes ? sh : tx) += diff * diff;
    }
  const uint32_t K = std::min(shape_modes, D);
  e.rmse = std::sqrt(all / (static_cast<double>(F) * D));
  e.shape_rmse = K > 0 ? std::sqrt(sh / (static_cast<double>(F) * K)) : 0.0;
  e.texture_rmse = D > K ? std::sqrt(tx / (static_cast<double>(F) * (D - K))) : 0.0;
  return e;
}

std::vector<double> model_scale(const Avatar& avatar, double floor) {
  const uint32_t D = avatar.parameter_count(), C = avatar.phoneme_class_count();
  std::vector<double> scale(D, 1.0);
  if (C == 0) return scale;
  for (uint32_t d = 0; d < D; ++d) {
    double mean = 0;
    for (uint32_t c = 0; c < C; ++c) mean += avatar.class_mean(c)[d];
    mean /= C;
    double var = 0;
    for (uint32_t c = 0; c < C; ++c) {
      const double dm = avatar.class_mean(c)[d] - mean;
      var += avatar.class_variance(c)[d] + dm * dm;
    }
    scale[d] = std::max(floor, std::sqrt(var / C));
  }
  return scale;
}

std::vector<double> dimension_scale(const std::vector<const ParameterTrack*>& tracks, double floor) {
  uint32_t D = 0;
  for (const ParameterTrack* t : tracks) D = std::max(D, t->dims);
  std::vector<double> sum(D, 0.0), sq(D, 0.0);
  double n = 0;
  for (const ParameterTrack* t : tracks) {
    if (t->dims != D) continue;
    for (uint32_t i = 0; i < t->frames; ++i)
      for (uint32_t d = 0; d < D; ++d) {
        sum[d] += t->row(i)[d];
        sq[d] += static_cast<double>(t->row(i)[d]) * t->row(i)[d];
      }
    n += t->frames;
  }
  std::vector<double> scale(D, 1.0);
  if (n <= 1) return scale;
  for (uint32_t d = 0; d < D; ++d) {
    const double mean = sum[d] / n;
    scale[d] = std::max(floor, std::sqrt(std::max(0.0, sq[d] / n - mean * mean)));
  }
  return scale;
}

}  // namespace facet::eval
