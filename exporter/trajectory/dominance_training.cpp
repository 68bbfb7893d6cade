// Step 7c — the dominance trajectory model, fitted by Levenberg-Marquardt (dominance_training.h).
#include "facet/exporter/dominance_training.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "facet/plan.hpp"

namespace facet::exporter {
namespace {

constexpr const char* kStep = "trajectory";
// Starting timing: plateau 0.3 of the phoneme (logit of 0.6), both rates 4 per (duration + 80 ms).
constexpr double kInitialPlateauLogit = 0.4054651081081644;   // log(0.6 / 0.4)
constexpr double kInitialLogRate = 1.3862943611198906;        // log(4)
// A segment takes part in a frame's residual when, at the starting rates, its exponent there can
// be below this (a bound: the plateau is at most half the segment). The fit is thereby an
// approximation of what the planner sums (every segment; the validation RMSE is computed that
// way): on the quality subject the fitted rates came out at 3.8 .. 12.4 and the weights within
// exp(+-5.3), and 12 and 24 gave the same validation RMSE to 4 digits, 12 in a third of the time.
constexpr double kTrainingReach = 12.0;

// Classes of an utterance's phonemes as the SDK resolves them (unknown symbols: silence).
std::vector<int32_t> phoneme_classes(const PhonemeClassTable& table, const std::vector<TimedPhoneme>& phonemes) {
  std::vector<int32_t> cls(phonemes.size());
  for (size_t i = 0; i < phonemes.size(); ++i) {
    const int c = table.classify(phonemes[i].symbol);
    cls[i] = c < 0 ? static_cast<int32_t>(table.silence_class) : c;
  }
  return cls;
}

double utterance_end(const std::vector<TimedPhoneme>& phonemes, double rate, long frames) {
  const double last = phonemes.empty() ? 0.0 : phonemes.back().end_s;
  return std::max(last, static_cast<double>(std::max<long>(frames - 1, 0)) / rate);
}

// Parameters of the fit, in unconstrained form: target, log weight (C x D each, row-major) and
// (logit(2 h), log r-, log r+) per class.
struct Parameters {
  std::vector<double> target, log_weight, timing;
};

// One residual: frame at time t, dimension d: (model - fitted) / scale. Parameter blocks per class
// slot s: target[c, d] (1), log_weight[c, d] (1), timing[c] (3).
class FrameCost final : public ceres::CostFunction {
 public:
  struct Seg {
    uint32_t slot;
    double centre, dur;
  };
  FrameCost(std::vector<Seg> segs, uint32_t slots, double t, double fitted, double inv_scale)
      : segs_(std::move(segs)), slots_(slots), t_(t), fitted_(fitted), inv_scale_(inv_scale) {
    set_num_residuals(1);
    for (uint32_t s = 0; s < slots; ++s) {
      mutable_parameter_block_sizes()->push_back(1);
      mutable_parameter_block_sizes()->push_back(1);
      mutable_parameter_block_sizes()->push_back(3);
    }
  }

  bool Evaluate(double const* const* p, double* residual, double** jac) const override {
    // u_i = log a_c - x_i; weights exp(u_i - u_max).
    const size_t S = segs_.size();
    double u_max = -std::numeric_limits<double>::infinity();
    u_.resize(S);
    dx_.resize(3 * S);
    for (size_t i = 0; i < S; ++i) {
      const Seg& g = segs_[i];
      const double* q = p[3 * g.slot + 2];
      const double sig = 1.0 / (1.0 + std::exp(-q[0]));
      const double h = 0.5 * sig;
      const bool before = t_ < g.centre;
      const double rate = std::exp(before ? q[1] : q[2]);
      const double denom = g.dur + kDominanceRateOffset_s;
      const double far = std::fabs(t_ - g.centre) - h * g.dur;
      double x = 0;
      dx_[3 * i] = dx_[3 * i + 1] = dx_[3 * i + 2] = 0;
      if (far > 0) {
        x = rate * far / denom;
        dx_[3 * i] = -rate / denom * g.dur * 0.5 * sig * (1 - sig);
        dx_[3 * i + (before ? 1 : 2)] = x;
      }
      u_[i] = p[3 * g.slot + 1][0] - x;
      u_max = std::max(u_max, u_[i]);
    }
    double W = 0, N = 0;
    for (size_t i = 0; i < S; ++i) {
      u_[i] = std::exp(u_[i] - u_max);
      W += u_[i];
      N += u_[i] * p[3 * segs_[i].slot][0];
    }
    const double y = N / W;
    residual[0] = (y - fitted_) * inv_scale_;
    if (!jac) return true;
    for (uint32_t s = 0; s < 3 * slots_; ++s)
      if (jac[s]) std::fill(jac[s], jac[s] + (s % 3 == 2 ? 3 : 1), 0.0);
    for (size_t i = 0; i < S; ++i) {
      const uint32_t s = segs_[i].slot;
      const double w = u_[i] / W * inv_scale_;
      const double dev = p[3 * s][0] - y;
      if (jac[3 * s]) jac[3 * s][0] += w;
      if (jac[3 * s + 1]) jac[3 * s + 1][0] += w * dev;
      if (jac[3 * s + 2])
        for (int k = 0; k < 3; ++k) jac[3 * s + 2][k] -= w * dev * dx_[3 * i + k];
    }
    return true;
  }

 private:
  std::vector<Seg> segs_;
  uint32_t slots_;
  double t_, fitted_, inv_scale_;
  mutable std::vector<double> u_, dx_;   // Ceres evaluates one residual block per thread at a time
};

// r * (x - centre) for each of n values.
class PriorCost final : public ceres::CostFunction {
 public:
  PriorCost(int n, double weight, std::vector<double> centre)
      : n_(n), weight_(weight), centre_(std::move(centre)) {
    set_num_residuals(n);
    mutable_parameter_block_sizes()->push_back(n);
  }
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    for (int i = 0; i < n_; ++i) r[i] = weight_ * (p[0][i] - centre_[static_cast<size_t>(i)]);
    if (jac && jac[0]) {
      std::fill(jac[0], jac[0] + n_ * n_, 0.0);
      for (int i = 0; i < n_; ++i) jac[0][i * n_ + i] = weight_;
    }
    return true;
  }

 private:
  int n_;
  double weight_;
  std::vector<double> centre_;
};

}  // namespace

Status train_dominance_model(const PhonemeClassTable& table, const Eigen::MatrixXd& initial_means,
                             const std::vector<TrajectoryUtterance>& train, const DominanceOptions& options,
                             DominanceModel* out, const DominanceModel* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index C = static_cast<Eigen::Index>(table.class_names.size()), D = initial_means.cols();
  if (initial_means.rows() != C || D == 0) return Status::error(kStep, "dominance model: means are not C x D");
  long frames = 0;
  for (const TrajectoryUtterance& u : train) {
    if (u.parameters.cols() != D) return Status::error(kStep, "dominance model: utterance " + u.id + " has other dimensions");
    frames += u.parameters.rows();
  }
  if (frames == 0) return Status::error(kStep, "dominance model: no training frames");
  // Spread of every dimension over the training frames.
  const Eigen::VectorXd scale = trajectory_spread(train, D);

  Parameters P;
  P.target.resize(static_cast<size_t>(C * D));
  P.log_weight.assign(static_cast<size_t>(C * D), 0.0);
  P.timing.resize(static_cast<size_t>(3 * C));
  for (Eigen::Index c = 0; c < C; ++c) {
    for (Eigen::Index d = 0; d < D; ++d) P.target[static_cast<size_t>(c * D + d)] = initial_means(c, d);
    P.timing[static_cast<size_t>(3 * c)] = kInitialPlateauLogit;
    P.timing[static_cast<size_t>(3 * c + 1)] = P.timing[static_cast<size_t>(3 * c + 2)] = kInitialLogRate;
  }
  if (start) {
    if (start->targets.rows() != C || start->targets.cols() != D || start->weights.rows() != C ||
        start->weights.cols() != D || start->timing.rows() != C || start->timing.cols() != 3)
      return Status::error(kStep, "dominance model: the starting model has other classes or dimensions");
    for (Eigen::Index c = 0; c < C; ++c) {
      for (Eigen::Index d = 0; d < D; ++d) {
        P.target[static_cast<size_t>(c * D + d)] = start->targets(c, d);
        P.log_weight[static_cast<size_t>(c * D + d)] = std::log(start->weights(c, d));
      }
      const double h = std::clamp(2.0 * start->timing(c, 0), 1e-6, 1.0 - 1e-6);
      P.timing[static_cast<size_t>(3 * c)] = std::log(h / (1.0 - h));
      P.timing[static_cast<size_t>(3 * c + 1)] = std::log(start->timing(c, 1));
      P.timing[static_cast<size_t>(3 * c + 2)] = std::log(start->timing(c, 2));
    }
  }

  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<bool> used(static_cast<size_t>(C), false);
  const double r0 = std::exp(kInitialLogRate);
  for (const TrajectoryUtterance& u : train) {
    const long F = u.parameters.rows();
    const std::vector<int32_t> cls = phoneme_classes(table, u.phonemes);
    const std::vector<DominanceSegment> segs = dominance_segments(
        u.phonemes, Span<const int32_t>(cls.data(), cls.size()), table.silence_class, utterance_end(u.phonemes, u.frame_rate_hz, F));
    if (segs.empty()) continue;
    for (long f = 0; f < F; ++f) {
      const double t = static_cast<double>(f) / u.frame_rate_hz;
      std::vector<FrameCost::Seg> near;
      std::vector<uint32_t> slot_class;
      for (const DominanceSegment& s : segs) {
        const double dur = std::max(s.end_s - s.start_s, 1e-3);
        const double dist = t < s.start_s ? s.start_s - t : (t > s.end_s ? t - s.end_s : 0.0);
        if (r0 * dist / (dur + kDominanceRateOffset_s) > kTrainingReach) continue;
        uint32_t slot = 0;
        while (slot < slot_class.size() && slot_class[slot] != s.class_index) ++slot;
        if (slot == slot_class.size()) slot_class.push_back(s.class_index);
        near.push_back({slot, 0.5 * (s.start_s + s.end_s), dur});
      }
      if (near.empty()) continue;
      for (Eigen::Index d = 0; d < D; ++d) {
        std::vector<double*> blocks;
        for (uint32_t c : slot_class) {
          blocks.push_back(&P.target[c * static_cast<size_t>(D) + static_cast<size_t>(d)]);
          blocks.push_back(&P.log_weight[c * static_cast<size_t>(D) + static_cast<size_t>(d)]);
          blocks.push_back(&P.timing[3 * c]);
        }
        problem.AddResidualBlock(new FrameCost(near, static_cast<uint32_t>(slot_class.size()), t, u.parameters(f, d),
                                               1.0 / scale(d)),
                                 nullptr, blocks);
      }
      for (uint32_t c : slot_class) used[c] = true;
    }
  }
  for (Eigen::Index c = 0; c < C; ++c) {
    if (!used[static_cast<size_t>(c)]) continue;
    for (Eigen::Index d = 0; d < D; ++d) {
      const size_t k = static_cast<size_t>(c * D + d);
      problem.AddResidualBlock(new PriorCost(1, options.target_prior / scale(d), {initial_means(c, d)}), nullptr,
                               &P.target[k]);
      problem.AddResidualBlock(new PriorCost(1, options.weight_prior, {0.0}), nullptr, &P.log_weight[k]);
    }
    problem.AddResidualBlock(new PriorCost(3, options.timing_prior, {kInitialPlateauLogit, kInitialLogRate, kInitialLogRate}),
                             nullptr, &P.timing[static_cast<size_t>(3 * c)]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = std::max(1, options.threads);
  so.function_tolerance = 1e-6;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return Status::error(kStep, "dominance model: the fit failed: " + summary.message);

  out->targets.resize(C, D);
  out->weights.resize(C, D);
  out->timing.resize(C, 3);
  for (Eigen::Index c = 0; c < C; ++c) {
    for (Eigen::Index d = 0; d < D; ++d) {
      out->targets(c, d) = P.target[static_cast<size_t>(c * D + d)];
      out->weights(c, d) = std::exp(std::clamp(P.log_weight[static_cast<size_t>(c * D + d)], -30.0, 30.0));
    }
    const double* q = &P.timing[static_cast<size_t>(3 * c)];
    out->timing(c, 0) = 0.5 / (1.0 + std::exp(-q[0]));
    out->timing(c, 1) = std::exp(std::clamp(q[1], -20.0, 20.0));
    out->timing(c, 2) = std::exp(std::clamp(q[2], -20.0, 20.0));
  }
  out->initial_cost = summary.initial_cost;
  out->final_cost = summary.final_cost;
  out->iterations = static_cast<int>(summary.iterations.size());
  out->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return Status::success();
}

Status plan_with_dominance(const DominanceModel& model, const PhonemeClassTable& table,
                           const std::vector<TimedPhoneme>& phonemes, double frame_rate_hz, long frame_count,
                           Eigen::MatrixXd* y) {
  const Eigen::Index C = model.targets.rows(), D = model.targets.cols();
  if (C != static_cast<Eigen::Index>(table.class_names.size())) return Status::error(kStep, "dominance model: class count differs");
  const std::vector<int32_t> cls = phoneme_classes(table, phonemes);
  const std::vector<DominanceSegment> segs = dominance_segments(phonemes, Span<const int32_t>(cls.data(), cls.size()),
                                                                table.silence_class,
                                                                utterance_end(phonemes, frame_rate_hz, frame_count));
  // Row-major float copies, as the asset stores them.
  std::vector<float> T(static_cast<size_t>(C * D)), A(static_cast<size_t>(C * D)), G(static_cast<size_t>(3 * C));
  for (Eigen::Index c = 0; c < C; ++c) {
    for (Eigen::Index d = 0; d < D; ++d) {
      T[static_cast<size_t>(c * D + d)] = static_cast<float>(model.targets(c, d));
      A[static_cast<size_t>(c * D + d)] = static_cast<float>(model.weights(c, d));
    }
    for (int k = 0; k < 3; ++k) G[static_cast<size_t>(3 * c + k)] = static_cast<float>(model.timing(c, k));
  }
  y->resize(frame_count, D);
  std::vector<double> row(static_cast<size_t>(D)), scratch(static_cast<size_t>(D));
  for (long f = 0; f < frame_count; ++f) {
    const facet::Status s = evaluate_dominance(segs, static_cast<uint32_t>(C), static_cast<uint32_t>(D), T, A, G,
                                               static_cast<double>(f) / frame_rate_hz, scratch, row);
    if (s != facet::Status::kOk) return Status::error(kStep, std::string("dominance model: evaluation failed: ") + status_name(s));
    for (Eigen::Index d = 0; d < D; ++d) (*y)(f, d) = row[static_cast<size_t>(d)];
  }
  return Status::success();
}

double dominance_rmse(const DominanceModel& model, const PhonemeClassTable& table,
                      const std::vector<TrajectoryUtterance>& utts, const Eigen::VectorXd& dim_scale) {
  return utterances_rmse(utts, dim_scale, [&](const TrajectoryUtterance& u, Eigen::MatrixXd* y) {
    return plan_with_dominance(model, table, u.phonemes, u.frame_rate_hz, u.parameters.rows(), y);
  });
}

}  // namespace facet::exporter
