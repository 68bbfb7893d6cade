// facet/plan.hpp — speech planning: timed phonemes -> a smooth trajectory of frame parameters.
//
// Two trajectory models: the class Gaussians below (every asset), and the dominance model at the
// end of this header (FACET_talking_head 1.3, optional), which plan_trajectory uses by default
// where the asset has one (PlanOptions::planner).
//
// Implements the trajectory synthesis of Ezzat, Geiger & Poggio 2002 ("Trainable videorealistic
// speech animation", used by the paper in section 4): each phoneme class has a Gaussian
// (mean mu_c, diagonal variance sigma_c^2) over the parameter vector [S, T]; for an utterance of F
// frames at the asset's frame rate, every parameter dimension y (F values) minimizes
//
//     (y - mu)^T D^T Sigma^-1 D (y - mu)  +  lambda * y^T W^T W y
//
// where mu_t, Sigma_t are the mean and variance of the class of the phoneme at frame t, W is the
// finite-difference operator of order Avatar::smoothness_order() (1 or 2; rows t = order..F-1, no
// boundary padding), lambda = Avatar::smoothness() * Avatar::smoothness_weights()[d] for dimension
// d (the asset's per-dimension weights, all 1 when it has none), and D is the duration weighting
// (an asset with full shape covariances plans the K shape dimensions together instead, see
// solve_trajectory_joint below):
//
//     D_tt = 1 / sqrt(n_p)   with n_p the number of frames of the phoneme that frame t lies in,
//
// so every phoneme pulls with the same total weight whatever its length (Ezzat et al.: "emphasize
// the shorter phonemes and de-emphasize the longer ones"); the exporter trains lambda under this
// same convention. The normal equations (D^T Sigma^-1 D + lambda W^T W) y = D^T Sigma^-1 D mu are
// symmetric positive definite and banded (tridiagonal for order 1, pentadiagonal for order 2),
// solved per dimension by a banded Cholesky factorization in O(F).
//
// Frame i stands for time i / frame_rate; its phoneme is the one whose [start_s, end_s) contains
// that time; times in gaps, before the first or after the last phoneme are silence. The trajectory
// has floor(end * rate) + 1 frames, end = the last phoneme's end_s (plus PlanOptions::tail_s).
//
//   std::vector<facet::TimedPhoneme> phones = {{"sil", 0.0, 0.2}, {"h", 0.2, 0.28}, ...};
//   facet::Trajectory traj;
//   facet::Error err = facet::plan_trajectory(avatar, phones, {}, &traj);
//   for (const std::string& w : traj.warnings()) std::fprintf(stderr, "%s\n", w.c_str());
//   std::vector<float> params(avatar.parameter_count());
//   traj.sample(0.5, params);   // no allocation; S = params[0..K), T = params[K..K+N)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "facet/alignment.h"
#include "facet/span.hpp"
#include "facet/status.hpp"

namespace facet {

class Avatar;

enum class UnknownPhonemePolicy : uint8_t {
  kInvalid = 0,
  kSilenceWithWarning = 1,  // map to the silence class, add a warning (default)
  kFail = 2,                // plan fails with Status::kUnknownPhoneme naming the phoneme
};

// Which of the asset's trajectory models plans the utterance.
enum class Planner : uint8_t {
  kAuto = 0,       // the dominance model where the asset has one, else the Gaussians (default)
  kGaussian = 1,   // the class Gaussians and the smoothness cost above (Ezzat et al.)
  kDominance = 2,  // the dominance model (below); kInvalidArgument if the asset has none
};

struct PlanOptions {
  UnknownPhonemePolicy unknown_phonemes = UnknownPhonemePolicy::kSilenceWithWarning;
  double tail_s = 0.0;        // silence appended after the last phoneme, seconds, >= 0
  float smoothness_scale = 1.0f;  // multiplies the asset's lambda (> 0); 1 = as trained (Gaussians only)
  Planner planner = Planner::kAuto;
  // Where the asset has a texture by shape (FACET_talking_head 1.4, Avatar::has_shape_texture):
  // after planning, each frame's texture weights become blend * planned + (1 - blend) * the
  // inverse-distance mean of the texture weights of the asset's training frames nearest to the
  // planned shape (docs/extensions/FACET_talking_head/README.md, "Texture by shape"). The shape is
  // left as planned. false plans the texture with the trajectory model alone.
  bool shape_texture = true;
};

// A planned utterance: F frames of D = K + N parameters at the asset's frame rate. Immutable after
// planning; sample() and frame() are const, allocation-free and safe from many threads.
class Trajectory {
 public:
  bool empty() const { return frame_count_ == 0; }
  uint32_t frame_count() const { return frame_count_; }
  uint32_t parameter_count() const { return shape_mode_count_ + prototype_count_; }
  uint32_t shape_mode_count() const { return shape_mode_count_; }
  uint32_t prototype_count() const { return prototype_count_; }
  double frame_rate_hz() const { return frame_rate_hz_; }
  double duration_s() const;   // (frame_count - 1) / frame_rate, 0 when empty

  // Parameters at time_s (seconds, clamped to [0, duration_s]): linear interpolation between the
  // two neighbouring frames, then the texture weights are clamped to >= 0 and renormalized to sum
  // 1 (the solve does not constrain them; if all are <= 0 the reference prototype gets weight 1).
  // `parameters` must have exactly parameter_count() elements (kBufferSize), time_s finite
  // (kNonFinite). No allocation.
  Status sample(double time_s, Span<float> parameters) const;

  // The raw solved frame i (D values, texture weights not renormalized); empty if out of range.
  Span<const float> frame(uint32_t i) const;
  // Class index of frame i (the phoneme class used as its target), -1 if out of range.
  int32_t frame_class(uint32_t i) const;

  // One line per phoneme that was mapped to silence ("unknown phoneme 'xx' (#3, 0.52 s) -> sil").
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  friend struct TrajectoryBuilder;
  uint32_t frame_count_ = 0;
  uint32_t shape_mode_count_ = 0;
  uint32_t prototype_count_ = 0;
  uint32_t reference_prototype_ = 0;
  double frame_rate_hz_ = 0;
  std::vector<float> frames_;        // F x D, row-major
  std::vector<int32_t> classes_;     // F
  std::vector<std::string> warnings_;
};

// Plans the trajectory of an utterance. Phonemes must be sorted with start_s <= end_s, finite,
// non-negative and non-overlapping (beyond kAlignmentTolerance_s): kInvalidArgument naming the
// index otherwise; an empty list gives kInvalidArgument. Allocates (the result). Takes under 1 ms
// for 10 s of speech (about 0.2 ms; 0.5-0.7 ms with the quality subject's texture by shape of 2925
// rows, docs/sdk.md). Thread safety: reentrant, the avatar is only read.
Error plan_trajectory(const Avatar& avatar, const std::vector<TimedPhoneme>& phonemes,
                      const PlanOptions& options, Trajectory* out);

// Same from an alignment file (.lab or .TextGrid, see facet/alignment.h); parse errors come back as
// kParseError (kIoError if unreadable) with the file:line message.
Error plan_trajectory_from_file(const Avatar& avatar, const std::string& path,
                                const PlanOptions& options, Trajectory* out);

// Solves one dimension of the cost above for F frames (exposed for tests and the exporter's
// lambda training): target[F], inv_variance_weight[F] (= D_tt^2 / sigma_t^2, > 0), lambda >= 0,
// order 1 or 2; writes y[F]. `scratch` needs trajectory_scratch_doubles(F) doubles (the banded
// factor). Returns kBufferSize for bad sizes, kInvalidArgument for a bad order, lambda or weight.
// No allocation. Thread safety: reentrant.
Status solve_trajectory_dimension(Span<const double> target, Span<const double> weight,
                                  double lambda, uint32_t order, Span<double> scratch,
                                  Span<double> y);

// Scratch size (doubles) that solve_trajectory_dimension needs for F frames.
constexpr size_t trajectory_scratch_doubles(size_t frame_count) { return 3 * frame_count; }

// Solves K dimensions of the cost together, for classes with full K x K covariances
// (FACET_talking_head 1.1 phonemes.shapeCovariances): minimizes
//     sum_t w_t (y_t - mu_t)^T P_c(t) (y_t - mu_t)  +  sum_k lambda_k * |W y_k|^2
// over y (F x K, frame-major: y[t * K + k]); target[F * K] holds mu_c(t) per frame, precision
// [C * K * K] the classes' inverse covariances (row-major, symmetric positive definite),
// frame_class[F] the class of each frame (< C), frame_weight[F] = D_tt^2 (> 0), lambda[K] >= 0,
// order 1 or 2. `scratch` needs trajectory_joint_scratch_doubles(F, K, order) doubles (a banded
// Cholesky factor of bandwidth order * K + K - 1). Returns kBufferSize for bad sizes,
// kInvalidArgument for bad values. No allocation. Thread safety: reentrant.
Status solve_trajectory_joint(uint32_t K, Span<const double> target, Span<const double> precision,
                              Span<const uint32_t> frame_class, Span<const double> frame_weight,
                              Span<const double> lambda, uint32_t order, Span<double> scratch,
                              Span<double> y);

constexpr size_t trajectory_joint_scratch_doubles(size_t frame_count, size_t K, uint32_t order) {
  return frame_count * K * (order * K + K);
}

// --- Dominance planning (FACET_talking_head 1.3, phonemes.dominance*) ------------------------------
//
// A coarticulation model after Cohen & Massaro (1993): each phoneme (and each silent stretch)
// pulls every parameter towards its class's target with a dominance that is flat over the middle
// of the phoneme and falls off exponentially before and after it. For segment i of class c, with
// start s_i, end e_i, duration d_i = max(e_i - s_i, 1 ms), centre m_i and the class's timing
// (h_c, r_c^-, r_c^+), at time t:
//
//     x_i(t) = r_c^{-|+} * max(0, |t - m_i| - h_c d_i) / (d_i + kDominanceRateOffset_s)
//
// (r^- where t < m_i), and dimension d of the frame is the dominance-weighted mean of the targets
//
//     y_d(t) = sum_i a_{c,d} exp(-(x_i - x_min)) T_{c,d}  /  sum_i a_{c,d} exp(-(x_i - x_min)),
//
// x_min = min_i x_i, the sums leaving out the segments with x_i - x_min > kDominanceCutoff. The
// segments of an utterance are its phonemes with their classes and, with the silence class, every
// gap before, between and after them up to the trajectory's end (dominance_segments). The
// exporter fits a, T and (h, r^-, r^+) to the training utterances by Levenberg-Marquardt.
struct DominanceSegment {
  uint32_t class_index = 0;
  double start_s = 0, end_s = 0;
};
constexpr double kDominanceRateOffset_s = 0.08;
constexpr double kDominanceCutoff = 30.0;

// The segments of an utterance: phonemes[i] with class classes[i] (< class count, -1: silence),
// and silence_class segments for the gaps (longer than 1 microsecond) before, between and after
// them up to end_s. Phonemes must be sorted (plan_trajectory checks them). Allocates.
std::vector<DominanceSegment> dominance_segments(const std::vector<TimedPhoneme>& phonemes,
                                                 Span<const int32_t> classes, uint32_t silence_class,
                                                 double end_s);

// One frame of the dominance model at time_s: out[D] from the segments and the model's
// targets[C * D], weights[C * D] (> 0) and timing[C * 3]; scratch holds D doubles. kBufferSize for
// bad sizes, kInvalidArgument for no segments, a class index >= C or a dimension whose weights sum
// to 0, kNonFinite for a non-finite time. No allocation. Thread safety: reentrant.
Status evaluate_dominance(Span<const DominanceSegment> segments, uint32_t class_count,
                          uint32_t parameter_count, Span<const float> targets, Span<const float> weights,
                          Span<const float> timing, double time_s, Span<double> scratch, Span<double> out);

// --- Texture by shape (FACET_talking_head 1.4, phonemes.shapeTexture) ------------------------------
//
// After planning, frame f's texture weights T_f become
//
//     b T_f + (1 - b) sum_j w_j T^(j) / sum_j w_j,   w_j = 1 / (kShapeTextureDistanceOffset + dist_j),
//
// the T^(j) the texture parts of the `neighbours` table rows nearest to the frame's planned shape
// S_f, dist_j = sqrt(sum_k ((S_f,k - S^(j)_k) / scale_k)^2) over the shape part of row j (rows
// ordered by the squared distance, ties going to the lower row); b is `blend`. The shape is left as planned. The exporter's table holds
// the fitted training frames.
constexpr double kShapeTextureDistanceOffset = 1e-3;

// Applies the texture by shape to `frames` (F x D floats, row-major, D = K + N): `table` holds
// R x D rows, `scale` K values > 0, 1 <= neighbours <= R, blend in [0, 1]. kBufferSize for sizes
// that do not fit, kInvalidArgument for bad neighbours, blend or scale, kNonFinite for a table
// value or a frame's shape that is not finite; the frames are untouched on every error. Finds each frame's rows in
// a k-d tree built over the table (exactly the rows a full sort would give); allocates the tree,
// about R (K + 3) doubles. Thread safety: reentrant.
Status apply_shape_texture(uint32_t shape_mode_count, uint32_t parameter_count, Span<const float> table,
                           Span<const float> scale, uint32_t neighbours, float blend, Span<float> frames);

}  // namespace facet
