// Step 7b — trajectory training (paper section 4; Ezzat, Geiger & Poggio 2002, section 4.3:
// class Gaussians from the analysed training frames, smoothness trained on held-out data).
#include "facet/exporter/trajectory_training.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "facet/plan.hpp"

namespace facet::exporter {
namespace {

constexpr const char* kStep = "trajectory";

// The inventory symbol an alignment symbol resolves to (as PhonemeClassTable::classify finds it),
// or "" for silence and unknown symbols.
std::string inventory_key(const PhonemeClassTable& t, const std::string& symbol) {
  const int c = t.classify(symbol);
  if (c < 0 || static_cast<uint32_t>(c) == t.silence_class) return {};
  const int e = t.inventory_entry(symbol);
  return e < 0 ? std::string() : t.inventory[static_cast<size_t>(e)].first;
}

// Gives every inventory symbol with at least `min_frames` training frames a class of its own,
// named "<class>/<symbol>" and falling back to its table class. A class keeps its most frequent
// symbol when every symbol it has would leave (so that no class is left without one).
void split_frequent_symbols(PhonemeClassTable* t, const std::vector<TrajectoryUtterance>& train,
                            uint32_t min_frames, std::vector<std::string>* split) {
  std::vector<std::pair<std::string, long>> count;
  for (const TrajectoryUtterance& u : train) {
    const long F = u.parameters.rows();
    size_t p = 0;
    for (long i = 0; i < F; ++i) {
      const double time = i / u.frame_rate_hz;
      while (p < u.phonemes.size() && u.phonemes[p].end_s <= time) ++p;
      if (p >= u.phonemes.size() || u.phonemes[p].start_s > time) continue;
      const std::string key = inventory_key(*t, u.phonemes[p].symbol);
      if (key.empty()) continue;
      auto it = std::find_if(count.begin(), count.end(), [&key](const auto& e) { return e.first == key; });
      if (it == count.end()) count.emplace_back(key, 1);
      else ++it->second;
    }
  }
  auto frames_of = [&count](const std::string& s) -> long {
    for (const auto& e : count)
      if (e.first == s) return e.second;
    return 0;
  };
  const size_t C = t->class_names.size();
  for (size_t c = 0; c < C; ++c) {
    if (c == t->silence_class) continue;
    std::vector<size_t> members, frequent;
    for (size_t i = 0; i < t->inventory.size(); ++i)
      if (t->inventory[i].second == c) {
        members.push_back(i);
        if (frames_of(t->inventory[i].first) >= static_cast<long>(min_frames)) frequent.push_back(i);
      }
    if (frequent.empty()) continue;
    std::stable_sort(frequent.begin(), frequent.end(), [&](size_t a, size_t b) {
      return frames_of(t->inventory[a].first) > frames_of(t->inventory[b].first);
    });
    // With every member frequent, the most frequent one stays and stands for the class.
    const size_t first = frequent.size() == members.size() ? 1 : 0;
    for (size_t k = first; k < frequent.size(); ++k) {
      auto& entry = t->inventory[frequent[k]];
      t->class_names.push_back(t->class_names[c] + "/" + entry.first);
      t->neighbour.push_back(static_cast<int>(c));
      entry.second = static_cast<uint32_t>(t->class_names.size() - 1);
      split->push_back(entry.first);
    }
  }
}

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
  Eigen::Index first_single = 0;
  if (!model.shape_precisions.empty() && model.shape_dimensions > 0) {
    const uint32_t K = model.shape_dimensions;
    const size_t C = model.shape_precisions.size(), Fs = static_cast<size_t>(F);
    std::vector<double> jt(Fs * K), jy(Fs * K), prec(C * K * K), lam(K), fw(Fs),
        js(trajectory_joint_scratch_doubles(Fs, K, model.order));
    std::vector<uint32_t> jc(Fs);
    for (size_t c = 0; c < C; ++c)
      for (uint32_t i = 0; i < K; ++i)
        for (uint32_t j = 0; j < K; ++j) prec[(c * K + i) * K + j] = model.shape_precisions[c](i, j);
    for (uint32_t k = 0; k < K; ++k)
      lam[k] = model.smoothness_weights.size() == D ? lambda * model.smoothness_weights[k] : lambda;
    for (size_t i = 0; i < Fs; ++i) {
      jc[i] = static_cast<uint32_t>(cls[i]);
      fw[i] = 1.0 / runs[i];
      for (uint32_t k = 0; k < K; ++k) jt[i * K + k] = model.means(cls[i], k);
    }
    const facet::Status st = solve_trajectory_joint(K, jt, prec, jc, fw, lam, model.order, js, jy);
    if (st != facet::Status::kOk)
      return Status::error(kStep, std::string("SDK joint trajectory solver: ") + status_name(st));
    for (size_t i = 0; i < Fs; ++i)
      for (uint32_t k = 0; k < K; ++k) (*y)(static_cast<Eigen::Index>(i), k) = jy[i * K + k];
    first_single = K;
  }
  for (Eigen::Index d = first_single; d < D; ++d) {
    for (long i = 0; i < F; ++i) {
      const int c = cls[static_cast<size_t>(i)];
      target[static_cast<size_t>(i)] = model.means(c, d);
      weight[static_cast<size_t>(i)] = 1.0 / (runs[static_cast<size_t>(i)] * model.variances(c, d));
    }
    const double lambda_d = model.smoothness_weights.size() == D ? lambda * model.smoothness_weights[d] : lambda;
    const facet::Status st = solve_trajectory_dimension(
        Span<const double>(target), Span<const double>(weight), lambda_d, model.order,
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

Eigen::VectorXd trajectory_spread(const std::vector<TrajectoryUtterance>& utts, Eigen::Index dimensions) {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(dimensions), sq = Eigen::VectorXd::Zero(dimensions);
  long n = 0;
  for (const TrajectoryUtterance& u : utts)
    for (Eigen::Index i = 0; i < u.parameters.rows() && u.parameters.cols() == dimensions; ++i) {
      mean += u.parameters.row(i).transpose();
      sq += u.parameters.row(i).transpose().array().square().matrix();
      ++n;
    }
  mean /= static_cast<double>(std::max<long>(1, n));
  return (sq / static_cast<double>(std::max<long>(1, n)) - mean.cwiseProduct(mean)).cwiseMax(1e-12).cwiseSqrt();
}

double utterances_rmse(const std::vector<TrajectoryUtterance>& utts, const Eigen::VectorXd& dim_scale,
                       const std::function<Status(const TrajectoryUtterance&, Eigen::MatrixXd*)>& plan) {
  double se = 0;
  long n = 0;
  for (const TrajectoryUtterance& u : utts) {
    Eigen::MatrixXd y;
    if (!plan(u, &y).ok()) return -1;
    const double r = trajectory_rmse(y, u.parameters, dim_scale);
    se += r * r * static_cast<double>(u.parameters.size());
    n += u.parameters.size();
  }
  return n > 0 ? std::sqrt(se / static_cast<double>(n)) : 0.0;
}

double planned_rmse(const TrajectoryModel& model, const std::vector<TrajectoryUtterance>& utts,
                    const Eigen::VectorXd& dim_scale) {
  return utterances_rmse(utts, dim_scale, [&](const TrajectoryUtterance& u, Eigen::MatrixXd* y) {
    return plan_with_model(model, u.phonemes, u.frame_rate_hz, u.parameters.rows(), model.smoothness, y);
  });
}

namespace {

// Normal equations, per dimension d in [d0, d1), of the least-squares fit of the class means to
// the fitted trajectories of `train`: the planned trajectory of dimension d is y = sum_c mu_c y_c,
// y_c the planner's response to class c's indicator (a banded solve each), so the squared error
// is mu^T H mu - 2 g^T mu + const.
Status mean_normal_equations(const TrajectoryModel& m, const std::vector<TrajectoryUtterance>& train, Eigen::Index d0,
                             Eigen::Index d1, std::vector<Eigen::MatrixXd>* H, std::vector<Eigen::VectorXd>* g) {
  const Eigen::Index C = m.means.rows(), D = m.means.cols();
  H->assign(static_cast<size_t>(d1 - d0), Eigen::MatrixXd::Zero(C, C));
  g->assign(static_cast<size_t>(d1 - d0), Eigen::VectorXd::Zero(C));
  for (const TrajectoryUtterance& u : train) {
    const long F = u.parameters.rows();
    std::vector<int> cls, runs;
    frame_classes(m.table, u.phonemes, u.frame_rate_hz, F, &cls, &runs);
    std::vector<int> present;
    for (int c : cls)
      if (std::find(present.begin(), present.end(), c) == present.end()) present.push_back(c);
    std::vector<double> target(static_cast<size_t>(F)), weight(static_cast<size_t>(F)), out(static_cast<size_t>(F)),
        scratch(trajectory_scratch_doubles(static_cast<size_t>(F)));
    Eigen::MatrixXd Y(F, static_cast<Eigen::Index>(present.size()));
    for (Eigen::Index d = d0; d < d1; ++d) {
      for (long i = 0; i < F; ++i)
        weight[static_cast<size_t>(i)] = 1.0 / (runs[static_cast<size_t>(i)] * m.variances(cls[static_cast<size_t>(i)], d));
      const double lambda = m.smoothness_weights.size() == D ? m.smoothness * m.smoothness_weights[d] : m.smoothness;
      for (size_t j = 0; j < present.size(); ++j) {
        for (long i = 0; i < F; ++i) target[static_cast<size_t>(i)] = cls[static_cast<size_t>(i)] == present[j] ? 1.0 : 0.0;
        const facet::Status st = solve_trajectory_dimension(Span<const double>(target), Span<const double>(weight), lambda,
                                                            m.order, Span<double>(scratch), Span<double>(out));
        if (st != facet::Status::kOk) return Status::error(kStep, std::string("SDK trajectory solver: ") + status_name(st));
        for (long i = 0; i < F; ++i) Y(i, static_cast<Eigen::Index>(j)) = out[static_cast<size_t>(i)];
      }
      const Eigen::MatrixXd YtY = Y.transpose() * Y;
      const Eigen::VectorXd Ytz = Y.transpose() * u.parameters.col(d);
      Eigen::MatrixXd& h = (*H)[static_cast<size_t>(d - d0)];
      Eigen::VectorXd& gg = (*g)[static_cast<size_t>(d - d0)];
      for (size_t a = 0; a < present.size(); ++a) {
        gg[present[a]] += Ytz[static_cast<Eigen::Index>(a)];
        for (size_t b = 0; b < present.size(); ++b)
          h(present[a], present[b]) += YtY(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
      }
    }
  }
  return Status::success();
}

// Normalized planning error of the validation utterances per group (shape [0, K), texture [K, D)):
// the squared sums, the frames, and the RMS of each group.
struct GroupErrors {
  double se_shape = 0, se_texture = 0;
  long frames = 0;
  double rms_shape = 0, rms_texture = 0;
};

Status group_errors(const TrajectoryModel& m, const std::vector<TrajectoryUtterance>& val, Eigen::Index K,
                    const Eigen::VectorXd& scale, GroupErrors* out) {
  const Eigen::Index D = m.means.cols();
  GroupErrors g;
  for (const TrajectoryUtterance& u : val) {
    Eigen::MatrixXd y;
    Status st = plan_with_model(m, u.phonemes, u.frame_rate_hz, u.parameters.rows(), m.smoothness, &y);
    if (!st.ok()) return st;
    const Eigen::Index F = std::min(y.rows(), u.parameters.rows());
    Eigen::ArrayXXd e = y.topRows(F) - u.parameters.topRows(F);
    e.rowwise() /= scale.transpose().array();
    g.se_shape += e.leftCols(K).square().sum();
    g.se_texture += e.rightCols(D - K).square().sum();
    g.frames += F;
  }
  g.rms_shape = g.frames && K ? std::sqrt(g.se_shape / (g.frames * K)) : 0.0;
  g.rms_texture = g.frames && D > K ? std::sqrt(g.se_texture / (g.frames * (D - K))) : 0.0;
  *out = g;
  return Status::success();
}

constexpr long kRefineLambdaSteps = 4;

// The refinement of one group's class means (dimensions [d0, d1)): for each lambda of `lambdas`
// (in variance units, `unit` the per-dimension inverse variances) and each gamma of `grid` (and
// infinity, the sample means), the refined means; keeps the pair with the lowest validation RMSE
// of the group (ties: the sample means). Writes the group's means, smoothness weights, gamma and
// lambda into m and returns the RMSE with the sample means at the incoming lambda and the best.
Status refine_group(TrajectoryModel* m, const std::vector<TrajectoryUtterance>& train,
                    const std::vector<TrajectoryUtterance>& val, Eigen::Index K, bool shape_group,
                    const std::vector<double>& grid, std::vector<double> lambdas, const Eigen::VectorXd& unit,
                    const Eigen::VectorXd& scale, double* rmse_sample, double* rmse_best) {
  const Eigen::Index C = m->means.rows(), D = m->means.cols();
  const Eigen::Index d0 = shape_group ? 0 : K, d1 = shape_group ? K : D;
  const Eigen::MatrixXd sample = m->means;
  const double lambda_in = shape_group ? m->shape_lambda : m->texture_lambda;
  // The lambdas within kRefineLambdaSteps grid steps of the incoming one (the refined means move
  // the best lambda by a few steps, not across the grid).
  std::sort(lambdas.begin(), lambdas.end());
  const auto at = std::find(lambdas.begin(), lambdas.end(), lambda_in);
  if (at == lambdas.end()) {
    lambdas.push_back(lambda_in);
  } else {
    const long k = at - lambdas.begin(), n = static_cast<long>(lambdas.size());
    lambdas = std::vector<double>(lambdas.begin() + std::max(0L, k - kRefineLambdaSteps),
                                  lambdas.begin() + std::min(n, k + kRefineLambdaSteps + 1));
  }
  std::vector<double> candidates = grid;
  candidates.push_back(std::numeric_limits<double>::infinity());
  double best = std::numeric_limits<double>::infinity(), best_gamma = best, best_lambda = lambda_in;
  Eigen::MatrixXd best_means = sample;
  *rmse_sample = 0;
  for (double lambda : lambdas) {
    m->smoothness_weights.segment(d0, d1 - d0) = lambda * unit.segment(d0, d1 - d0);
    std::vector<Eigen::MatrixXd> H;
    std::vector<Eigen::VectorXd> g;
    Status st = mean_normal_equations(*m, train, d0, d1, &H, &g);
    if (!st.ok()) return st;
    for (double gamma : candidates) {
      m->means = sample;
      if (std::isfinite(gamma)) {
        // Per dimension the regularized normal equations A_d mu_d = b_d. The texture group keeps
        // every class's sum over its dimensions (1 for the texture weights) at that of its sample
        // mean, sigma_c: with a multiplier nu per class, mu_d = A_d^-1 (b_d - nu) and
        // sum_d mu_d = sigma give nu = (sum_d A_d^-1)^-1 (sum_d A_d^-1 b_d - sigma).
        std::vector<Eigen::LDLT<Eigen::MatrixXd>> A(static_cast<size_t>(d1 - d0));
        std::vector<Eigen::VectorXd> b(static_cast<size_t>(d1 - d0));
        for (Eigen::Index d = d0; d < d1; ++d) {
          Eigen::MatrixXd Ad = H[static_cast<size_t>(d - d0)];
          Eigen::VectorXd bd = g[static_cast<size_t>(d - d0)];
          for (Eigen::Index c = 0; c < C; ++c) {
            // A class no training frame plans (none of its own) keeps its mean.
            const double r = Ad(c, c) > 0 ? gamma * static_cast<double>(m->class_frames[static_cast<size_t>(c)]) : 1.0;
            Ad(c, c) += r;
            bd[c] += r * sample(c, d);
          }
          A[static_cast<size_t>(d - d0)].compute(Ad);
          b[static_cast<size_t>(d - d0)] = bd;
        }
        Eigen::VectorXd nu = Eigen::VectorXd::Zero(C);
        if (!shape_group) {
          Eigen::MatrixXd S = Eigen::MatrixXd::Zero(C, C);
          Eigen::VectorXd s = -sample.middleCols(d0, d1 - d0).rowwise().sum();
          for (size_t k = 0; k < A.size(); ++k) {
            S += A[k].solve(Eigen::MatrixXd::Identity(C, C));
            s += A[k].solve(b[k]);
          }
          nu = S.ldlt().solve(s);
        }
        for (Eigen::Index d = d0; d < d1; ++d)
          m->means.col(d) = A[static_cast<size_t>(d - d0)].solve(b[static_cast<size_t>(d - d0)] - nu);
      }
      GroupErrors e;
      st = group_errors(*m, val, K, scale, &e);
      if (!st.ok()) return st;
      const double r = shape_group ? e.rms_shape : e.rms_texture;
      const bool plain = !std::isfinite(gamma) && lambda == lambda_in;
      if (plain) *rmse_sample = r;
      // The plain model (sample means, incoming lambda) wins ties.
      if (r < best - (plain ? -1e-12 : 1e-9)) {
        best = r, best_gamma = gamma, best_lambda = lambda;
        best_means = m->means;
      }
    }
  }
  m->means = sample;
  m->means.middleCols(d0, d1 - d0) = best_means.middleCols(d0, d1 - d0);
  m->smoothness_weights.segment(d0, d1 - d0) = best_lambda * unit.segment(d0, d1 - d0);
  (shape_group ? m->shape_lambda : m->texture_lambda) = best_lambda;
  (shape_group ? m->shape_mean_gamma : m->texture_mean_gamma) = best_gamma;
  *rmse_best = best;
  return Status::success();
}

}  // namespace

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
  const size_t table_classes = m.table.class_names.size();
  if (options.min_symbol_frames > 0) split_frequent_symbols(&m.table, train, options.min_symbol_frames, &m.split_symbols);
  const size_t C = m.table.class_names.size();
  // A split-off symbol's frames count for its table class too, so that the table class (the
  // fallback of its rarer symbols and aliases) keeps the statistics of all its sounds.
  std::vector<int> parent(C, -1);
  for (size_t c = table_classes; c < C; ++c) parent[c] = m.table.neighbour[c];
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(C), D);
  Eigen::MatrixXd sq = sum;
  const bool full = options.full_shape_covariance && options.shape_dimensions > 0 && options.shape_dimensions < D;
  const Eigen::Index KS = full ? static_cast<Eigen::Index>(options.shape_dimensions) : 0;
  std::vector<Eigen::MatrixXd> sxx(full ? C : 0, Eigen::MatrixXd::Zero(KS, KS));
  m.class_frames.assign(C, 0);
  Eigen::VectorXd gsum = Eigen::VectorXd::Zero(D), gsq = gsum;
  long total = 0;
  for (const TrajectoryUtterance& u : train) {
    if (u.parameters.cols() != D) return Status::error(kStep, "utterance " + u.id + ": parameter count differs");
    std::vector<int> cls, runs;
    frame_classes(m.table, u.phonemes, u.frame_rate_hz, u.parameters.rows(), &cls, &runs);
    for (Eigen::Index i = 0; i < u.parameters.rows(); ++i) {
      const int c = cls[static_cast<size_t>(i)];
      for (int k = c; k >= 0; k = parent[static_cast<size_t>(k)]) {
        sum.row(k) += u.parameters.row(i);
        sq.row(k) += u.parameters.row(i).array().square().matrix();
        if (full) sxx[static_cast<size_t>(k)] += u.parameters.row(i).head(KS).transpose() * u.parameters.row(i).head(KS);
        ++m.class_frames[static_cast<size_t>(k)];
      }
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
    if (full) {
      const Eigen::RowVectorXd mu = m.means.row(ci).head(KS);
      Eigen::MatrixXd S = sxx[c] / static_cast<double>(n) - mu.transpose() * mu;
      const double alpha = static_cast<double>(KS) / static_cast<double>(n + KS);
      Eigen::MatrixXd Sd = S.diagonal().asDiagonal();
      S = (1 - alpha) * S + alpha * Sd;
      for (Eigen::Index k = 0; k < KS; ++k) {
        // The floored variance on the diagonal; the correlations kept.
        const double v = m.variances(ci, k), s0 = std::max(S(k, k), 1e-300);
        const double g = std::sqrt(v / s0);
        S.row(k) *= g;
        S.col(k) *= g;
      }
      for (Eigen::Index k = 0; k < KS; ++k) S(k, k) = m.variances(ci, k);
      sxx[c] = 0.5 * (S + S.transpose());
    }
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
      if (full) sxx[c] = sxx[static_cast<size_t>(n)];
      m.warnings.push_back("phoneme class '" + m.table.class_names[c] +
                           "' has no training frames; using class '" +
                           m.table.class_names[static_cast<size_t>(n)] + "'");
    } else {
      m.means.row(ci) = gmean.transpose();
      m.variances.row(ci) = gvar.transpose();
      m.warnings.push_back("phoneme class '" + m.table.class_names[c] +
                           "' has no training frames; using the global mean");
      if (full) sxx[c] = Eigen::MatrixXd(gvar.head(KS).asDiagonal());
    }
  }
  if (full) {
    m.shape_dimensions = static_cast<uint32_t>(KS);
    m.shape_covariances = sxx;
    for (const Eigen::MatrixXd& S : sxx) {
      const Eigen::LLT<Eigen::MatrixXd> llt(S);
      if (llt.info() != Eigen::Success) return Status::error(kStep, "a class shape covariance is not positive definite");
      const Eigen::MatrixXd P = llt.solve(Eigen::MatrixXd::Identity(KS, KS));
      m.shape_precisions.push_back(0.5 * (P + P.transpose()));
    }
  }
  // Lambda by grid search on the validation utterances.
  std::vector<double> grid = options.lambda_grid;
  if (grid.empty())
    for (int e = -12; e <= 12; ++e) grid.push_back(std::pow(10.0, e / 4.0));
  const std::vector<TrajectoryUtterance>& val = validation.empty() ? train : validation;
  const Eigen::VectorXd scale = gvar.cwiseSqrt();
  const bool grouped = options.shape_dimensions > 0 && options.shape_dimensions < D;
  if (!grouped) {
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
  // Grouped: lambda in units of each dimension's training variance; the two groups' errors are
  // independent (the dimensions are solved apart), so each group takes its own best lambda.
  const Eigen::Index K = options.shape_dimensions;
  const Eigen::VectorXd unit = gvar.cwiseMax(1e-8).cwiseInverse();
  const std::vector<double> tex_grid = options.texture_lambda_grid.empty() ? grid : options.texture_lambda_grid;
  std::vector<double> lambdas = grid;
  lambdas.insert(lambdas.end(), tex_grid.begin(), tex_grid.end());
  std::sort(lambdas.begin(), lambdas.end());
  lambdas.erase(std::unique(lambdas.begin(), lambdas.end()), lambdas.end());
  m.smoothness = 1;
  double best_s = std::numeric_limits<double>::infinity(), best_t = best_s, se_s_best = 0, se_t_best = 0;
  long n = 0;
  for (double lambda : lambdas) {
    m.smoothness_weights = lambda * unit;
    GroupErrors e;
    Status st = group_errors(m, val, K, scale, &e);
    if (!st.ok()) return st;
    const double se_s = e.se_shape, se_t = e.se_texture, rs = e.rms_shape, rt = e.rms_texture;
    n = e.frames;
    const bool in_s = std::find(grid.begin(), grid.end(), lambda) != grid.end();
    const bool in_t = std::find(tex_grid.begin(), tex_grid.end(), lambda) != tex_grid.end();
    if (in_s && in_t) m.lambda_curve.emplace_back(lambda, n ? std::sqrt((se_s + se_t) / (n * D)) : 0.0);
    if (in_s) m.shape_lambda_curve.emplace_back(lambda, rs);
    if (in_t) m.texture_lambda_curve.emplace_back(lambda, rt);
    if (in_s && rs < best_s - 1e-12) best_s = rs, se_s_best = se_s, m.shape_lambda = lambda;
    if (in_t && rt < best_t - 1e-12) best_t = rt, se_t_best = se_t, m.texture_lambda = lambda;
  }
  m.smoothness_weights = unit;
  m.smoothness_weights.head(K) *= m.shape_lambda;
  m.smoothness_weights.tail(D - K) *= m.texture_lambda;
  double best = n ? std::sqrt((se_s_best + se_t_best) / (n * D)) : 0.0;
  // Refining a group's means changes its best lambda, so the two are chosen together (over the
  // group's lambda grid). Joint (full-covariance) shape dimensions are not refined.
  const bool refine_shape = !options.shape_mean_gamma_grid.empty() && m.shape_precisions.empty();
  const bool refine_texture = !options.texture_mean_gamma_grid.empty();
  if (refine_shape || refine_texture) {
    double rs = std::sqrt(se_s_best / std::max<double>(1.0, static_cast<double>(n * K)));
    double rt = std::sqrt(se_t_best / std::max<double>(1.0, static_cast<double>(n * (D - K))));
    m.shape_rmse_sample_means = m.shape_rmse_refined = rs;
    m.texture_rmse_sample_means = m.texture_rmse_refined = rt;
    if (refine_shape) {
      Status st = refine_group(&m, train, val, K, true, options.shape_mean_gamma_grid, grid, unit, scale,
                               &m.shape_rmse_sample_means, &m.shape_rmse_refined);
      if (!st.ok()) return st;
      rs = m.shape_rmse_refined;
    }
    if (refine_texture) {
      Status st = refine_group(&m, train, val, K, false, options.texture_mean_gamma_grid, tex_grid, unit, scale,
                               &m.texture_rmse_sample_means, &m.texture_rmse_refined);
      if (!st.ok()) return st;
      rt = m.texture_rmse_refined;
    }
    best = std::sqrt((rs * rs * K + rt * rt * (D - K)) / D);
  }
  m.validation_rmse = best;
  *out = std::move(m);
  return Status::success();
}

}  // namespace facet::exporter
