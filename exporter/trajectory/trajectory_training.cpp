// Step 7b — trajectory training (paper section 4; Ezzat, Geiger & Poggio 2002, section 4.3:
// class Gaussians from the analysed training frames, smoothness trained on held-out data).
#include "facet/exporter/trajectory_training.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "facet/plan.hpp"

namespace facet::exporter {
namespace {

constexpr const char* kStep = "trajectory";

}  // namespace

void frame_classes(const PhonemeClassTable& table, const std::vector<TimedPhoneme>& phonemes,
                   double rate, long F, std::vector<int>* classes, std::vector<int>* runs) {
  classes->assign(static_cast<size_t>(F), static_cast<int>(table.silence_class));
  std::vector<long> instance(static_cast<size_t>(F), -1);
  size_t p = 0;
  for (long i = 0; i < F; ++i) {
    const double t = i / rate;
    while (p < phonemes.size() && phonemes[p].end_s <= t) ++p;
    if (p < phonemes.size() && phonemes[p].start_s <= t && t < phonemes[p].end_s) {
      const int c = table.classify(phonemes[p].symbol);
      (*classes)[static_cast<size_t>(i)] = c >= 0 ? c : static_cast<int>(table.silence_class);
      instance[static_cast<size_t>(i)] = static_cast<long>(p);
    }
  }
  // Run lengths: frames of the same phoneme instance (gaps: each silent stretch is one run).
  runs->assign(static_cast<size_t>(F), 1);
  long i = 0;
  while (i < F) {
    long j = i + 1;
    while (j < F && instance[static_cast<size_t>(j)] == instance[static_cast<size_t>(i)] &&
           (*classes)[static_cast<size_t>(j)] == (*classes)[static_cast<size_t>(i)])
      ++j;
    for (long k = i; k < j; ++k) (*runs)[static_cast<size_t>(k)] = static_cast<int>(j - i);
    i = j;
  }
}

Status plan_with_model(const TrajectoryModel& model, const std::vector<TimedPhoneme>& phonemes,
                       double rate, long F, double lambda, Eigen::MatrixXd* y) {
  std::vector<int> cls, runs;
  frame_classes(model.table, phonemes, rate, F, &cls, &runs);
  const Eigen::Index D = model.means.cols();
  y->resize(F, D);
  std::vector<double> target(static_cast<size_t>(F)), weight(static_cast<size_t>(F)),
      out(static_cast<size_t>(F)), scratch(trajectory_scratch_doubles(static_cast<size_t>(F)));
  for (Eigen::Index d = 0; d < D; ++d) {
    for (long i = 0; i < F; ++i) {
      const int c = cls[static_cast<size_t>(i)];
      target[static_cast<size_t>(i)] = model.means(c, d);
      weight[static_cast<size_t>(i)] = 1.0 / (runs[static_cast<size_t>(i)] * model.variances(c, d));
    }
    const facet::Status st = solve_trajectory_dimension(
        Span<const double>(target), Span<const double>(weight), lambda, model.order,
        Span<double>(scratch), Span<double>(out));
    if (st != facet::Status::kOk)
      return Status::error(kStep, std::string("SDK trajectory solver: ") + status_name(st));
    for (long i = 0; i < F; ++i) (*y)(i, d) = out[static_cast<size_t>(i)];
  }
  return Status::success();
}

double trajectory_rmse(const Eigen::MatrixXd& planned, const Eigen::MatrixXd& fitted,
                       const Eigen::VectorXd& scale) {
  const Eigen::Index F = std::min(planned.rows(), fitted.rows());
  if (F == 0) return 0;
  Eigen::ArrayXXd d = planned.topRows(F) - fitted.topRows(F);
  if (scale.size() == d.cols()) d.rowwise() /= scale.transpose().array();
  return std::sqrt(d.square().mean());
}

Status train_trajectory_model(const PhonemeClassTable& base_table,
                              const std::vector<TrajectoryUtterance>& train,
                              const std::vector<TrajectoryUtterance>& validation,
                              const TrajectoryOptions& options, TrajectoryModel* out) {
  if (train.empty()) return Status::error(kStep, "no training utterances");
  const Eigen::Index D = train[0].parameters.cols();
  TrajectoryModel m;
  m.table = base_table;
  m.order = options.order;
  // Symbols outside the table: a class of their own, near the class their first letter suggests.
  for (const auto* set : {&train, &validation})
    for (const TrajectoryUtterance& u : *set)
      for (const TimedPhoneme& p : u.phonemes)
        if (m.table.classify(p.symbol) < 0) {
          m.table.add_symbol_class(p.symbol, static_cast<int>(m.table.silence_class));
          m.warnings.push_back("unknown phoneme '" + p.symbol + "' (utterance " + u.id +
                               ") got its own class");
        }
  const size_t C = m.table.class_names.size();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(C), D);
  Eigen::MatrixXd sq = sum;
  m.class_frames.assign(C, 0);
  Eigen::VectorXd gsum = Eigen::VectorXd::Zero(D), gsq = gsum;
  long total = 0;
  for (const TrajectoryUtterance& u : train) {
    if (u.parameters.cols() != D) return Status::error(kStep, "utterance " + u.id + ": parameter count differs");
    std::vector<int> cls, runs;
    frame_classes(m.table, u.phonemes, u.frame_rate_hz, u.parameters.rows(), &cls, &runs);
    for (Eigen::Index i = 0; i < u.parameters.rows(); ++i) {
      const int c = cls[static_cast<size_t>(i)];
      sum.row(c) += u.parameters.row(i);
      sq.row(c) += u.parameters.row(i).array().square().matrix();
      ++m.class_frames[static_cast<size_t>(c)];
      gsum += u.parameters.row(i).transpose();
      gsq += u.parameters.row(i).transpose().array().square().matrix();
      ++total;
    }
  }
  if (total < 2) return Status::error(kStep, "too few training frames for the trajectory model");
  const Eigen::VectorXd gmean = gsum / total;
  const Eigen::VectorXd gvar = (gsq / total - gmean.cwiseProduct(gmean)).cwiseMax(1e-12);
  const Eigen::VectorXd floor = options.variance_floor_fraction * gvar + Eigen::VectorXd::Constant(D, 1e-8);
  m.means.resize(static_cast<Eigen::Index>(C), D);
  m.variances.resize(static_cast<Eigen::Index>(C), D);
  std::vector<uint8_t> have(C, 0);
  for (size_t c = 0; c < C; ++c) {
    const long n = m.class_frames[c];
    if (n == 0) continue;
    have[c] = 1;
    const Eigen::Index ci = static_cast<Eigen::Index>(c);
    m.means.row(ci) = sum.row(ci) / n;
    Eigen::RowVectorXd var = sq.row(ci) / n - m.means.row(ci).cwiseProduct(m.means.row(ci));
    m.variances.row(ci) = var.cwiseMax(floor.transpose());
  }
  // Empty classes borrow from their neighbour (following the chain), else the global statistics.
  for (size_t c = 0; c < C; ++c) {
    if (have[c]) continue;
    int n = m.table.neighbour[c];
    for (int hop = 0; hop < static_cast<int>(C) && n >= 0 && !have[static_cast<size_t>(n)]; ++hop)
      n = m.table.neighbour[static_cast<size_t>(n)];
    const Eigen::Index ci = static_cast<Eigen::Index>(c);
    if (n >= 0 && have[static_cast<size_t>(n)]) {
      m.means.row(ci) = m.means.row(n);
      m.variances.row(ci) = m.variances.row(n);
      m.warnings.push_back("phoneme class '" + m.table.class_names[c] +
                           "' has no training frames; using class '" +
                           m.table.class_names[static_cast<size_t>(n)] + "'");
    } else {
      m.means.row(ci) = gmean.transpose();
      m.variances.row(ci) = gvar.transpose();
      m.warnings.push_back("phoneme class '" + m.table.class_names[c] +
                           "' has no training frames; using the global mean");
    }
  }
  // Lambda by grid search on the validation utterances.
  std::vector<double> grid = options.lambda_grid;
  if (grid.empty())
    for (int e = -12; e <= 12; ++e) grid.push_back(std::pow(10.0, e / 4.0));
  const std::vector<TrajectoryUtterance>& val = validation.empty() ? train : validation;
  const Eigen::VectorXd scale = gvar.cwiseSqrt();
  double best = std::numeric_limits<double>::infinity();
  for (double lambda : grid) {
    double se = 0;
    long n = 0;
    for (const TrajectoryUtterance& u : val) {
      Eigen::MatrixXd y;
      Status st = plan_with_model(m, u.phonemes, u.frame_rate_hz, u.parameters.rows(), lambda, &y);
      if (!st.ok()) return st;
      const double r = trajectory_rmse(y, u.parameters, scale);
      se += r * r * static_cast<double>(u.parameters.rows());
      n += u.parameters.rows();
    }
    const double rmse = n ? std::sqrt(se / n) : 0.0;
    m.lambda_curve.emplace_back(lambda, rmse);
    if (rmse < best - 1e-12) {
      best = rmse;
      m.smoothness = lambda;
    }
  }
  m.validation_rmse = best;
  *out = std::move(m);
  return Status::success();
}

}  // namespace facet::exporter
