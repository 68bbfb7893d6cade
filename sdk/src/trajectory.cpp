// Speech trajectory planning after Ezzat, Geiger & Poggio 2002 (paper section 4): per parameter
// dimension a banded SPD solve of (D^T Sigma^-1 D + lambda W^T W) y = D^T Sigma^-1 D mu. See plan.hpp
// for the cost and the duration weighting D.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "avatar_data.h"
#include "facet/avatar.hpp"
#include "facet/plan.hpp"
#include "frame_geometry.h"
#include "row_tree.h"

namespace facet {

// (W^T W)[t][t + k] for the difference operator of `order` on F frames (rows r = 0 .. F-1-order,
// row r has the binomial coefficients with alternating signs at columns r .. r+order).
static double wtw_entry(uint32_t order, size_t F, size_t t, size_t k) {
  static const double kCoeff[3][3] = {{1, 0, 0}, {-1, 1, 0}, {1, -2, 1}};
  if (F <= order) return 0.0;
  const size_t last_row = F - 1 - order;
  double sum = 0;
  // Rows r with r <= t and t + k <= r + order.
  const size_t r_lo = t + k >= order ? t + k - order : 0;
  const size_t r_hi = std::min(t, last_row);
  for (size_t r = r_lo; r <= r_hi && r_hi != static_cast<size_t>(-1); ++r) {
    if (r > t) break;
    sum += kCoeff[order][t - r] * kCoeff[order][t + k - r];
  }
  return sum;
}

Status solve_trajectory_dimension(Span<const double> target, Span<const double> weight, double lambda,
                                  uint32_t order, Span<double> scratch, Span<double> y) {
  const size_t F = target.size;
  if (F == 0 || weight.size != F || y.size != F || scratch.size < trajectory_scratch_doubles(F))
    return Status::kBufferSize;
  if (order != 1 && order != 2) return Status::kInvalidArgument;
  if (!(lambda >= 0) || !std::isfinite(lambda)) return Status::kInvalidArgument;
  for (size_t t = 0; t < F; ++t)
    if (!(weight[t] > 0) || !std::isfinite(weight[t]) || !std::isfinite(target[t])) return Status::kInvalidArgument;
  double* Dg = scratch.data;          // pivots of L D L^T
  double* l1 = scratch.data + F;      // l1[i] = L[i][i-1]
  double* l2 = scratch.data + 2 * F;  // l2[i] = L[i][i-2]
  std::fill(l1, l1 + 2 * F, 0.0);
  // Band of A = diag(weight) + lambda W^T W, entries generated as the factorization needs them.
  // For order 1 the second off-diagonal is zero and the same recurrences give the tridiagonal LDL^T.
  for (size_t i = 0; i < F; ++i) {
    const double a0 = weight[i] + lambda * wtw_entry(order, F, i, 0);
    double di = a0;
    if (i >= 1) di -= l1[i] * l1[i] * Dg[i - 1];
    if (i >= 2) di -= l2[i] * l2[i] * Dg[i - 2];
    if (!(di > 0)) return Status::kInternal;  // cannot happen for an SPD matrix
    Dg[i] = di;
    if (i + 1 < F) {
      const double a1 = lambda * wtw_entry(order, F, i, 1);
      double v = a1;
      if (i >= 1) v -= l2[i + 1] * l1[i] * Dg[i - 1];
      l1[i + 1] = v / di;
    }
    if (i + 2 < F) l2[i + 2] = lambda * wtw_entry(order, F, i, 2) / di;
  }
  // Forward: L z = b, then z /= D; backward: L^T y = z.
  for (size_t i = 0; i < F; ++i) {
    double z = weight[i] * target[i];
    if (i >= 1) z -= l1[i] * y[i - 1];
    if (i >= 2) z -= l2[i] * y[i - 2];
    y[i] = z;
  }
  for (size_t i = 0; i < F; ++i) y[i] /= Dg[i];
  for (size_t i = F; i-- > 0;) {
    double v = y[i];
    if (i + 1 < F) v -= l1[i + 1] * y[i + 1];
    if (i + 2 < F) v -= l2[i + 2] * y[i + 2];
    y[i] = v;
  }
  return Status::kOk;
}

Status solve_trajectory_joint(uint32_t K, Span<const double> target, Span<const double> precision,
                              Span<const uint32_t> frame_class, Span<const double> frame_weight,
                              Span<const double> lambda, uint32_t order, Span<double> scratch,
                              Span<double> y) {
  const size_t F = frame_class.size;
  if (K == 0 || F == 0 || target.size != F * K || frame_weight.size != F || lambda.size != K || y.size != F * K ||
      precision.size == 0 || precision.size % (size_t{K} * K) != 0)
    return Status::kBufferSize;
  if (order != 1 && order != 2) return Status::kInvalidArgument;
  if (scratch.size < trajectory_joint_scratch_doubles(F, K, order)) return Status::kBufferSize;
  const size_t C = precision.size / (size_t{K} * K);
  for (size_t k = 0; k < K; ++k)
    if (!(lambda[k] >= 0) || !std::isfinite(lambda[k])) return Status::kInvalidArgument;
  for (size_t t = 0; t < F; ++t)
    if (frame_class[t] >= C || !(frame_weight[t] > 0) || !std::isfinite(frame_weight[t])) return Status::kInvalidArgument;
  for (size_t i = 0; i < F * K; ++i)
    if (!std::isfinite(target[i])) return Status::kInvalidArgument;
  const size_t n = F * K, b = size_t{order} * K + K - 1, w = b + 1;
  // Lower band of A, row i at scratch[i * w + (i - j)] for j in [i - b, i].
  double* L = scratch.data;
  auto entry = [&](size_t i, size_t j) -> double {   // A[i][j], j <= i
    const size_t ti = i / K, ki = i % K, tj = j / K, kj = j % K;
    double a = 0;
    if (ti == tj) a += frame_weight[ti] * precision[(size_t{frame_class[ti]} * K + ki) * K + kj];
    if (ki == kj && ti - tj <= order) a += lambda[ki] * wtw_entry(order, F, tj, ti - tj);
    return a;
  };
  for (size_t i = 0; i < n; ++i) {
    const size_t j0 = i >= b ? i - b : 0;
    for (size_t j = j0; j <= i; ++j) {
      double s = entry(i, j);
      const size_t p0 = std::max(j0, j >= b ? j - b : 0);
      for (size_t p = p0; p < j; ++p) s -= L[i * w + (i - p)] * L[j * w + (j - p)];
      if (j == i) {
        if (!(s > 0)) return Status::kInvalidArgument;   // a precision that is not positive definite
        L[i * w] = std::sqrt(s);
      } else {
        L[i * w + (i - j)] = s / L[j * w];
      }
    }
  }
  // Right-hand side w_t P_c mu_t, then L z = r and L^T y = z.
  for (size_t t = 0; t < F; ++t)
    for (size_t k = 0; k < K; ++k) {
      const double* P = precision.data + (size_t{frame_class[t]} * K + k) * K;
      double r = 0;
      for (size_t m = 0; m < K; ++m) r += P[m] * target[t * K + m];
      y[t * K + k] = frame_weight[t] * r;
    }
  for (size_t i = 0; i < n; ++i) {
    double s = y[i];
    for (size_t p = i >= b ? i - b : 0; p < i; ++p) s -= L[i * w + (i - p)] * y[p];
    y[i] = s / L[i * w];
  }
  for (size_t i = n; i-- > 0;) {
    double s = y[i];
    for (size_t q = i + 1; q < std::min(n, i + b + 1); ++q) s -= L[q * w + (q - i)] * y[q];
    y[i] = s / L[i * w];
  }
  return Status::kOk;
}

double Trajectory::duration_s() const {
  return frame_count_ > 1 ? (frame_count_ - 1) / frame_rate_hz_ : 0.0;
}

Span<const float> Trajectory::frame(uint32_t i) const {
  if (i >= frame_count_) return {};
  const size_t D = parameter_count();
  return Span<const float>(frames_.data() + i * D, D);
}

int32_t Trajectory::frame_class(uint32_t i) const { return i < frame_count_ ? classes_[i] : -1; }

Status Trajectory::sample(double time_s, Span<float> parameters) const {
  if (empty()) return Status::kInvalidArgument;
  const size_t D = parameter_count();
  if (parameters.size != D || !parameters.data) return Status::kBufferSize;
  if (!std::isfinite(time_s)) return Status::kNonFinite;
  const double x = std::clamp(time_s * frame_rate_hz_, 0.0, static_cast<double>(frame_count_ - 1));
  const uint32_t i0 = static_cast<uint32_t>(x);
  const uint32_t i1 = std::min(i0 + 1, frame_count_ - 1);
  const float f = static_cast<float>(x - i0);
  const float* a = frames_.data() + i0 * D;
  const float* b = frames_.data() + i1 * D;
  for (size_t j = 0; j < D; ++j) parameters[j] = a[j] + f * (b[j] - a[j]);
  float* t = parameters.data + shape_mode_count_;
  normalize_texture_weights(t, prototype_count_, reference_prototype_, t);
  return Status::kOk;
}

// x_i(t) of facet/plan.hpp's dominance model for one segment; g = its class's timing.
static double dominance_exponent(const DominanceSegment& s, const float* g, double t) {
  const double dur = std::max(s.end_s - s.start_s, 1e-3);
  const double centre = 0.5 * (s.start_s + s.end_s);
  const double far = std::max(0.0, std::fabs(t - centre) - static_cast<double>(g[0]) * dur);
  return static_cast<double>(t < centre ? g[1] : g[2]) * far / (dur + kDominanceRateOffset_s);
}

std::vector<DominanceSegment> dominance_segments(const std::vector<TimedPhoneme>& phonemes, Span<const int32_t> classes,
                                                 uint32_t silence_class, double end_s) {
  std::vector<DominanceSegment> out;
  out.reserve(2 * phonemes.size() + 1);
  double at = 0;
  constexpr double kMinGap_s = 1e-6;
  for (size_t i = 0; i < phonemes.size(); ++i) {
    const TimedPhoneme& p = phonemes[i];
    if (p.start_s > at + kMinGap_s) out.push_back({silence_class, at, p.start_s});
    const int32_t c = i < classes.size && classes[i] >= 0 ? classes[i] : static_cast<int32_t>(silence_class);
    out.push_back({static_cast<uint32_t>(c), p.start_s, p.end_s});
    at = std::max(at, p.end_s);
  }
  if (end_s > at + kMinGap_s) out.push_back({silence_class, at, end_s});
  return out;
}

Status evaluate_dominance(Span<const DominanceSegment> segments, uint32_t class_count, uint32_t parameter_count,
                          Span<const float> targets, Span<const float> weights, Span<const float> timing, double time_s,
                          Span<double> scratch, Span<double> out) {
  const size_t C = class_count, D = parameter_count;
  if (targets.size != C * D || weights.size != C * D || timing.size != C * 3 || out.size != D || scratch.size < D ||
      (D > 0 && (!out.data || !scratch.data)) || !targets.data || !weights.data || !timing.data)
    return Status::kBufferSize;
  if (segments.size == 0 || !segments.data) return Status::kInvalidArgument;
  if (!std::isfinite(time_s)) return Status::kNonFinite;
  double x_min = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < segments.size; ++i) {
    if (segments[i].class_index >= C) return Status::kInvalidArgument;
    if (!std::isfinite(segments[i].start_s) || !std::isfinite(segments[i].end_s)) return Status::kNonFinite;
    x_min = std::min(x_min, dominance_exponent(segments[i], timing.data + 3 * segments[i].class_index, time_s));
  }
  double* num = out.data;
  double* den = scratch.data;
  std::fill(num, num + D, 0.0);
  std::fill(den, den + D, 0.0);
  for (size_t i = 0; i < segments.size; ++i) {
    const uint32_t c = segments[i].class_index;
    const double x = dominance_exponent(segments[i], timing.data + 3 * c, time_s) - x_min;
    if (x > kDominanceCutoff) continue;
    const double e = std::exp(-x);
    const float* a = weights.data + c * D;
    const float* T = targets.data + c * D;
    for (size_t d = 0; d < D; ++d) {
      const double w = e * static_cast<double>(a[d]);
      num[d] += w * static_cast<double>(T[d]);
      den[d] += w;
    }
  }
  for (size_t d = 0; d < D; ++d) {
    if (!(den[d] > 0) || !std::isfinite(den[d])) return Status::kInvalidArgument;   // weights not > 0
    num[d] /= den[d];
  }
  return Status::kOk;
}

// Whether the shape part (the first K of D values) of each of F frames is finite.
static bool shapes_finite(const float* frames, size_t F, size_t K, size_t D) {
  for (size_t f = 0; f < F; ++f)
    for (size_t j = 0; j < K; ++j)
      if (!std::isfinite(frames[f * D + j])) return false;
  return true;
}

// Each frame's texture weights drawn towards its nearest rows' (plan.hpp, "Texture by shape").
static void blend_shape_texture(const RowTree& tree, size_t neighbours, double blend, size_t F, float* frames) {
  const size_t K = tree.K, D = tree.D;
  RowSearch search;
  std::vector<double> mean(D - K);
  for (size_t f = 0; f < F; ++f) {
    float* y = frames + f * D;
    const std::vector<std::pair<double, uint32_t>>& best = search.nearest(tree, y, neighbours);
    std::fill(mean.begin(), mean.end(), 0.0);
    double wsum = 0;
    for (const auto& [s2, r] : best) {
      const double w = 1.0 / (kShapeTextureDistanceOffset + std::sqrt(s2));
      const float* row = tree.table + size_t{r} * D;
      for (size_t j = K; j < D; ++j) mean[j - K] += w * row[j];
      wsum += w;
    }
    for (size_t j = K; j < D; ++j) y[j] = static_cast<float>(blend * y[j] + (1.0 - blend) * mean[j - K] / wsum);
  }
}

struct TrajectoryBuilder {
  // The planned frames' last step, after either planner: the texture by shape where the asset
  // has one and the options ask for it (with the tree built at load; apply_shape_texture builds
  // its own), then the result handed out.
  static Error finish(const Avatar::Data& d, const PlanOptions& options, std::vector<std::string> warnings,
                      Trajectory* tr, Trajectory* out) {
    if (options.shape_texture && d.shape_texture_table) {
      const size_t K = d.mode_count, D = size_t{d.mode_count} + d.prototype_count, F = tr->frame_count_;
      if (!shapes_finite(tr->frames_.data(), F, K, D))
        return Error::make(Status::kNonFinite, "texture by shape: a planned shape is not finite");
      const RowTree tree{d.shape_texture_table, d.shape_texture_scale, K, D, d.shape_texture_order, d.shape_texture_nodes};
      blend_shape_texture(tree, d.shape_texture_neighbours, d.shape_texture_blend, F, tr->frames_.data());
    }
    tr->warnings_ = std::move(warnings);
    *out = std::move(*tr);
    return {};
  }

  static Error plan(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes, const PlanOptions& options,
                    Trajectory* out) {
    if (!out) return Error::make(Status::kInvalidArgument, "out is null");
    *out = Trajectory();
    if (!avatar.loaded()) return Error::make(Status::kInvalidArgument, "avatar is not loaded");
    if (phonemes.empty()) return Error::make(Status::kInvalidArgument, "no phonemes");
    if (options.unknown_phonemes != UnknownPhonemePolicy::kSilenceWithWarning &&
        options.unknown_phonemes != UnknownPhonemePolicy::kFail)
      return Error::make(Status::kInvalidArgument, "PlanOptions::unknown_phonemes is invalid");
    if (!(options.tail_s >= 0) || !std::isfinite(options.tail_s))
      return Error::make(Status::kInvalidArgument, "PlanOptions::tail_s must be finite and >= 0");
    if (!(options.smoothness_scale > 0) || !std::isfinite(options.smoothness_scale))
      return Error::make(Status::kInvalidArgument, "PlanOptions::smoothness_scale must be > 0");
    if (options.planner != Planner::kAuto && options.planner != Planner::kGaussian &&
        options.planner != Planner::kDominance)
      return Error::make(Status::kInvalidArgument, "PlanOptions::planner is invalid");
    if (options.planner == Planner::kDominance && !avatar.has_dominance_model())
      return Error::make(Status::kInvalidArgument, "PlanOptions::planner is kDominance but the asset has no dominance model");
    const Avatar::Data& d = *avatar.data();
    char buf[256];
    std::vector<std::string> warnings;
    std::vector<int32_t> cls(phonemes.size());
    for (size_t i = 0; i < phonemes.size(); ++i) {
      const TimedPhoneme& p = phonemes[i];
      if (!std::isfinite(p.start_s) || !std::isfinite(p.end_s)) {
        std::snprintf(buf, sizeof buf, "phoneme #%zu: non-finite time", i);
        return Error::make(Status::kNonFinite, buf);
      }
      if (p.start_s < 0 || p.end_s < p.start_s) {
        std::snprintf(buf, sizeof buf, "phoneme #%zu ('%s'): needs 0 <= start_s <= end_s", i, p.symbol.c_str());
        return Error::make(Status::kInvalidArgument, buf);
      }
      if (i > 0 && (p.start_s < phonemes[i - 1].start_s || p.start_s < phonemes[i - 1].end_s - kAlignmentTolerance_s)) {
        std::snprintf(buf, sizeof buf, "phoneme #%zu ('%s' at %.3f s): not sorted or overlaps its predecessor", i,
                      p.symbol.c_str(), p.start_s);
        return Error::make(Status::kInvalidArgument, buf);
      }
      int32_t c = avatar.phoneme_class(p.symbol.c_str());
      if (c < 0 && (p.symbol == kSilenceSymbol || normalize_phoneme_label(p.symbol) == kSilenceSymbol))
        c = static_cast<int32_t>(d.silence_class);
      if (c < 0) {
        std::snprintf(buf, sizeof buf, "unknown phoneme '%.64s' (#%zu at %.3f s) mapped to silence", p.symbol.c_str(),
                      i, p.start_s);
        if (options.unknown_phonemes == UnknownPhonemePolicy::kFail) {
          std::snprintf(buf, sizeof buf, "unknown phoneme '%.64s' (#%zu at %.3f s) is not in the inventory",
                        p.symbol.c_str(), i, p.start_s);
          return Error::make(Status::kUnknownPhoneme, buf);
        }
        warnings.emplace_back(buf);
        c = static_cast<int32_t>(d.silence_class);
      }
      cls[i] = c;
    }

    const double rate = d.frame_rate_hz;
    const double end_s = phonemes.back().end_s + options.tail_s;
    const double frames_d = std::floor(end_s * rate) + 1.0;
    if (frames_d > 1e7) return Error::make(Status::kInvalidArgument, "utterance too long (more than 1e7 frames)");
    const size_t F = static_cast<size_t>(frames_d);

    // Segment of each frame: the phoneme containing its time, or a silence run (gap, lead, tail).
    // seg[f] >= 0 is a phoneme index; -1 - g is gap run g.
    std::vector<int64_t> seg(F);
    size_t p = 0;
    int64_t gap_id = -1;
    bool in_gap = false;
    for (size_t f = 0; f < F; ++f) {
      const double t = f / rate;
      while (p < phonemes.size() && phonemes[p].end_s <= t) ++p;
      if (p < phonemes.size() && phonemes[p].start_s <= t + 1e-9) {
        seg[f] = static_cast<int64_t>(p);
        in_gap = false;
      } else {
        if (!in_gap) --gap_id, in_gap = true;
        seg[f] = gap_id;
      }
    }
    // A phoneme shorter than a frame interval gets the frame nearest its midpoint, unless that
    // would empty the frame's segment (keeps short closures such as /p/ visible).
    std::vector<uint32_t> count_ph(phonemes.size(), 0);
    for (size_t f = 0; f < F; ++f)
      if (seg[f] >= 0) ++count_ph[static_cast<size_t>(seg[f])];
    for (size_t i = 0; i < phonemes.size(); ++i) {
      if (count_ph[i] > 0) continue;
      const double mid = 0.5 * (phonemes[i].start_s + phonemes[i].end_s);
      const size_t f = std::min(F - 1, static_cast<size_t>(std::lround(mid * rate)));
      if (seg[f] >= 0 && count_ph[static_cast<size_t>(seg[f])] <= 1) continue;
      if (seg[f] >= 0) --count_ph[static_cast<size_t>(seg[f])];
      seg[f] = static_cast<int64_t>(i);
      count_ph[i] = 1;
    }
    // Frames per segment (run of equal seg values; gaps counted per run).
    std::vector<double> duration_weight(F);
    for (size_t f = 0; f < F;) {
      size_t g = f;
      while (g < F && seg[g] == seg[f]) ++g;
      size_t n = g - f;
      if (seg[f] >= 0) n = count_ph[static_cast<size_t>(seg[f])];
      for (size_t k = f; k < g; ++k) duration_weight[k] = 1.0 / static_cast<double>(std::max<size_t>(n, 1));
      f = g;
    }

    Trajectory tr;
    tr.frame_count_ = static_cast<uint32_t>(F);
    tr.shape_mode_count_ = d.mode_count;
    tr.prototype_count_ = d.prototype_count;
    tr.reference_prototype_ = d.reference_prototype;
    tr.frame_rate_hz_ = rate;
    const size_t D = size_t{d.mode_count} + d.prototype_count;
    tr.frames_.resize(F * D);
    tr.classes_.resize(F);
    for (size_t f = 0; f < F; ++f)
      tr.classes_[f] = seg[f] >= 0 ? cls[static_cast<size_t>(seg[f])] : static_cast<int32_t>(d.silence_class);

    const bool dominance = options.planner == Planner::kDominance ||
                           (options.planner == Planner::kAuto && avatar.has_dominance_model());
    if (dominance) {
      const std::vector<DominanceSegment> segs = dominance_segments(phonemes, Span<const int32_t>(cls.data(), cls.size()),
                                                                    d.silence_class, end_s);
      const size_t C = d.class_count;
      std::vector<double> row(D), den(D);
      const Span<const float> targets(d.dominance_targets, C * D), weights(d.dominance_weights, C * D),
          timing(d.dominance_timing, C * 3);
      // Only the segments that can pass the cutoff, so that long utterances cost O(F): a segment
      // at distance dist from t has x >= r_min * dist / (d_max + offset) (r_min the smallest rate,
      // d_max the longest segment), and x_min is at most x_near, the x of the segment nearest t;
      // segments farther than (cutoff + x_near) (d_max + offset) / r_min would be cut anyway.
      double r_min = std::numeric_limits<double>::infinity(), d_max = 1e-3;
      for (const DominanceSegment& sg : segs) {
        r_min = std::min({r_min, static_cast<double>(timing[3 * sg.class_index + 1]),
                          static_cast<double>(timing[3 * sg.class_index + 2])});
        d_max = std::max(d_max, sg.end_s - sg.start_s);
      }
      // The margin: segments are sorted by start and, up to the alignment tolerance, by end; and a
      // segment shorter than 1 ms counts as 1 ms long, so its plateau may reach up to 0.5 ms past
      // its interval.
      const double margin = 2 * kAlignmentTolerance_s + 0.5e-3;
      size_t near = 0;
      for (size_t f = 0; f < F; ++f) {
        const double t = f / rate;
        while (near + 1 < segs.size() && segs[near].end_s <= t) ++near;
        const double x_near = dominance_exponent(segs[near], timing.data + 3 * segs[near].class_index, t);
        const double reach = (kDominanceCutoff + x_near) * (d_max + kDominanceRateOffset_s) / r_min + margin;
        const size_t lo = static_cast<size_t>(
            std::partition_point(segs.begin(), segs.begin() + static_cast<std::ptrdiff_t>(near),
                                 [&](const DominanceSegment& sg) { return sg.end_s < t - reach; }) -
            segs.begin());
        const size_t hi = static_cast<size_t>(
            std::partition_point(segs.begin() + static_cast<std::ptrdiff_t>(near) + 1, segs.end(),
                                 [&](const DominanceSegment& sg) { return sg.start_s <= t + reach; }) -
            segs.begin());
        const Status s = evaluate_dominance(Span<const DominanceSegment>(segs.data() + lo, hi - lo), d.class_count,
                                            static_cast<uint32_t>(D), targets, weights, timing, t, den, row);
        if (s != Status::kOk) return Error::make(s, "dominance trajectory evaluation failed");
        for (size_t j = 0; j < D; ++j) tr.frames_[f * D + j] = static_cast<float>(row[j]);
      }
      return finish(d, options, std::move(warnings), &tr, out);
    }
    const double lambda = static_cast<double>(d.smoothness) * options.smoothness_scale;
    std::vector<double> target(F), weight(F), y(F), scratch(trajectory_scratch_doubles(F));
    size_t first_single = 0;   // dimensions below this were solved jointly
    if (d.shape_precisions && d.mode_count > 0) {
      const uint32_t K = d.mode_count;
      const size_t C = d.class_count;
      std::vector<double> jt(F * K), jy(F * K), prec(C * K * K), lam(K),
          js(trajectory_joint_scratch_doubles(F, K, d.smoothness_order));
      std::vector<uint32_t> jc(F);
      for (size_t i = 0; i < prec.size(); ++i) prec[i] = d.shape_precisions[i];
      for (uint32_t k = 0; k < K; ++k) lam[k] = lambda * static_cast<double>(d.smoothness_weights[k]);
      for (size_t f = 0; f < F; ++f) {
        jc[f] = static_cast<uint32_t>(tr.classes_[f]);
        for (uint32_t k = 0; k < K; ++k) jt[f * K + k] = d.class_means[jc[f] * D + k];
      }
      const Status s = solve_trajectory_joint(K, jt, prec, jc, duration_weight, lam, d.smoothness_order, js, jy);
      if (s != Status::kOk) return Error::make(s, "joint shape trajectory solve failed");
      for (size_t f = 0; f < F; ++f)
        for (uint32_t k = 0; k < K; ++k) tr.frames_[f * D + k] = static_cast<float>(jy[f * K + k]);
      first_single = K;
    }
    for (size_t j = first_single; j < D; ++j) {
      for (size_t f = 0; f < F; ++f) {
        const size_t c = static_cast<size_t>(tr.classes_[f]);
        target[f] = d.class_means[c * D + j];
        weight[f] = duration_weight[f] / d.class_variances[c * D + j];
      }
      const Status s = solve_trajectory_dimension(target, weight, lambda * static_cast<double>(d.smoothness_weights[j]),
                                                  d.smoothness_order, scratch, y);
      if (s != Status::kOk) return Error::make(s, "trajectory solve failed");
      for (size_t f = 0; f < F; ++f) tr.frames_[f * D + j] = static_cast<float>(y[f]);
    }
    return finish(d, options, std::move(warnings), &tr, out);
  }
};

Status apply_shape_texture(uint32_t shape_mode_count, uint32_t parameter_count, Span<const float> table,
                           Span<const float> scale, uint32_t neighbours, float blend, Span<float> frames) {
  const size_t K = shape_mode_count, D = parameter_count;
  if (K == 0 || D <= K || table.size == 0 || table.size % D != 0 || scale.size != K || frames.size % D != 0)
    return Status::kBufferSize;
  const size_t R = table.size / D, F = frames.size / D;
  if (neighbours < 1 || neighbours > R || !(blend >= 0 && blend <= 1)) return Status::kInvalidArgument;
  for (size_t j = 0; j < K; ++j)
    if (!(scale[j] > 0) || !std::isfinite(scale[j])) return Status::kInvalidArgument;
  if (!shapes_finite(frames.data, F, K, D)) return Status::kNonFinite;
  for (size_t i = 0; i < table.size; ++i)
    if (!std::isfinite(table[i])) return Status::kNonFinite;
  std::vector<uint32_t> order;
  std::vector<RowTreeNode> nodes;
  build_row_tree(table.data, R, K, D, scale.data, &order, &nodes);
  blend_shape_texture(RowTree{table.data, scale.data, K, D, order.data(), nodes.data()}, neighbours, blend, F, frames.data);
  return Status::kOk;
}

Error plan_trajectory(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes, const PlanOptions& options,
                      Trajectory* out) {
  return TrajectoryBuilder::plan(avatar, phonemes, options, out);
}

Error plan_trajectory_from_file(const Avatar& avatar, const std::string& path, const PlanOptions& options,
                                Trajectory* out) {
  if (out) *out = Trajectory();
  std::vector<TimedPhoneme> phones;
  const format::Error e = parse_alignment_file(path, &phones);
  if (!e.ok()) {
    const Status s = e.code == format::ErrorCode::kIoError ? Status::kIoError
                     : e.code == format::ErrorCode::kInvalidArgument ? Status::kInvalidArgument
                                                                     : Status::kParseError;
    return Error::make(s, e.to_string());
  }
  return plan_trajectory(avatar, phones, options, out);
}

}  // namespace facet
