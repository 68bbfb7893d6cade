// Step 6a — Levenberg-Marquardt fit of shape and pose to both views' landmarks (paper section 3,
// eq. 10-11; Ceres Solver's LM with a dense QR linear solver).
#include "facet/exporter/shape_fit.h"

#include <cmath>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

namespace facet::exporter {
namespace {

constexpr const char* kStep = "fitting";

// Residual of one landmark observation: projection of (pose applied to) a point that is either
// fixed (rigid landmark) or base + J * s (non-rigid vertex, J = scaled modes).
struct LandmarkResidual {
  const Intrinsics* in;
  cv::Matx33d Rc;
  cv::Vec3d tc;
  cv::Vec3d base;
  const double* basis = nullptr;   // 3 x K row-major, nullptr for a rigid point
  int K = 0;
  cv::Point2d observed;

  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    const T* pose = params[0];
    T X[3] = {T(base[0]), T(base[1]), T(base[2])};
    if (basis) {
      const T* s = params[1];
      for (int k = 0; k < K; ++k) {
        X[0] += T(basis[0 * K + k]) * s[k];
        X[1] += T(basis[1 * K + k]) * s[k];
        X[2] += T(basis[2 * K + k]) * s[k];
      }
    }
    T Xp[3];
    ceres::AngleAxisRotatePoint(pose, X, Xp);
    Xp[0] += pose[3];
    Xp[1] += pose[4];
    Xp[2] += pose[5];
    T Xc[3];
    for (int r = 0; r < 3; ++r)
      Xc[r] = T(Rc(r, 0)) * Xp[0] + T(Rc(r, 1)) * Xp[1] + T(Rc(r, 2)) * Xp[2] + T(tc[r]);
    if (Xc[2] <= T(1e-6)) return false;
    T uv[2];
    project_camera_point(*in, Xc, uv);
    residual[0] = uv[0] - T(observed.x);
    residual[1] = uv[1] - T(observed.y);
    return true;
  }
};

struct PriorResidual {
  int K;
  double weight;
  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    for (int k = 0; k < K; ++k) residual[k] = T(weight) * params[0][k];
    return true;
  }
};

}  // namespace

std::vector<int> default_view2_ignored_landmarks() {
  std::vector<int> ids;
  for (int id = 0; id <= 16; ++id)
    if (id != 8) ids.push_back(id);
  return ids;
}

cv::Vec3d apply_pose(const std::array<double, 6>& pose, const cv::Vec3d& X) {
  double out[3];
  ceres::AngleAxisRotatePoint(pose.data(), X.val, out);
  return {out[0] + pose[3], out[1] + pose[4], out[2] + pose[5]};
}

ShapeFitter::ShapeFitter(ShapeFitModel model) : model_(std::move(model)) {
  vertex_of_landmark_.assign(kLandmarkCount, -1);
  for (size_t v = 0; v < model_.topology.vertices.size(); ++v)
    if (model_.topology.vertices[v].landmark >= 0)
      vertex_of_landmark_[static_cast<size_t>(model_.topology.vertices[v].landmark)] = static_cast<int>(v);
}

std::vector<cv::Vec3d> ShapeFitter::vertices(const Eigen::VectorXd& s) const {
  const Eigen::VectorXd V = model_.pdm.reconstruct(s);
  std::vector<cv::Vec3d> out(static_cast<size_t>(V.size() / 3));
  for (size_t i = 0; i < out.size(); ++i) out[i] = {V[3 * i], V[3 * i + 1], V[3 * i + 2]};
  return out;
}

std::vector<cv::Point2d> ShapeFitter::project_vertices(int view, const std::array<double, 6>& pose,
                                                       const Eigen::VectorXd& s) const {
  std::vector<cv::Point2d> px;
  for (const cv::Vec3d& X : vertices(s))
    px.push_back(project(model_.cameras[static_cast<size_t>(view)], apply_pose(pose, X)));
  return px;
}

Status ShapeFitter::fit(const ViewLandmarks& view0, const ViewLandmarks& view1,
                        const ShapeFit* init, ShapeFit* out) const {
  const int K = model_.pdm.mode_count();
  ShapeFit f;
  f.s = Eigen::VectorXd::Zero(K);
  if (init) {
    f.pose = init->pose;
    if (init->s.size() == K) f.s = init->s;
  }
  // Scaled modes per vertex, row-major 3 x K.
  const int L = model_.pdm.vertex_count();
  std::vector<double> basis(static_cast<size_t>(L) * 3 * static_cast<size_t>(K));
  for (int v = 0; v < L; ++v)
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < K; ++k)
        basis[(static_cast<size_t>(v) * 3 + static_cast<size_t>(r)) * static_cast<size_t>(K) + static_cast<size_t>(k)] =
            model_.pdm.modes(3 * v + r, k) * std::sqrt(model_.pdm.eigenvalues[k]);
  ceres::Problem problem;
  std::vector<double> s(f.s.data(), f.s.data() + K);
  std::vector<LandmarkResidual> functors;
  int observations = 0;
  std::vector<uint8_t> is_rigid(kLandmarkCount, 0), ignored2(kLandmarkCount, 0);
  for (int id : model_.rigid_ids) is_rigid[static_cast<size_t>(id)] = 1;
  for (int id : model_.view2_ignored)
    if (id >= 0 && id < kLandmarkCount) ignored2[static_cast<size_t>(id)] = 1;
  for (int view = 0; view < 2; ++view) {
    const ViewLandmarks& lm = view == 0 ? view0 : view1;
    if (!lm.present) continue;
    const ModelCamera& cam = model_.cameras[static_cast<size_t>(view)];
    for (int id = 0; id < kLandmarkCount; ++id) {
      const size_t ii = static_cast<size_t>(id);
      if (!lm.visible[ii] || (view == 1 && ignored2[ii])) continue;
      const int vtx = vertex_of_landmark_[ii];
      LandmarkResidual r{&cam.intrinsics, cam.R, cam.t, {}, nullptr, K, lm.points[ii]};
      if (vtx >= 0 && K > 0) {
        const Eigen::Index o = 3 * vtx;
        r.base = {model_.pdm.mean[o], model_.pdm.mean[o + 1], model_.pdm.mean[o + 2]};
        r.basis = &basis[static_cast<size_t>(vtx) * 3 * static_cast<size_t>(K)];
      } else if (vtx >= 0) {
        const Eigen::Index o = 3 * vtx;
        r.base = {model_.pdm.mean[o], model_.pdm.mean[o + 1], model_.pdm.mean[o + 2]};
      } else if (is_rigid[ii]) {
        r.base = model_.rigid_model[ii];
      } else {
        continue;
      }
      auto* cost = new ceres::DynamicAutoDiffCostFunction<LandmarkResidual, 8>(new LandmarkResidual(r));
      cost->AddParameterBlock(6);
      std::vector<double*> blocks{f.pose.data()};
      if (r.basis) {
        cost->AddParameterBlock(K);
        blocks.push_back(s.data());
      }
      cost->SetNumResiduals(2);
      problem.AddResidualBlock(cost, new ceres::HuberLoss(model_.huber_px), blocks);
      ++observations;
    }
  }
  if (observations < 6)
    return Status::error(kStep, "only " + std::to_string(observations) + " landmark observations");
  if (K > 0 && problem.HasParameterBlock(s.data())) {
    auto* prior = new ceres::DynamicAutoDiffCostFunction<PriorResidual, 8>(
        new PriorResidual{K, model_.prior_weight});
    prior->AddParameterBlock(K);
    prior->SetNumResiduals(K);
    problem.AddResidualBlock(prior, nullptr, s.data());
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opt.max_num_iterations = model_.max_iterations;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  opt.function_tolerance = 1e-10;
  opt.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  try {
    ceres::Solve(opt, &problem, &summary);
  } catch (const std::exception& e) {
    return Status::error(kStep, std::string("Ceres: ") + e.what());
  }
  if (!summary.IsSolutionUsable())
    return Status::error(kStep, "Ceres: " + summary.message);
  for (int k = 0; k < K; ++k) f.s[k] = s[static_cast<size_t>(k)];
  // Plain (non-robust) RMS over the observations.
  double sum = 0;
  for (int view = 0; view < 2; ++view) {
    const ViewLandmarks& lm = view == 0 ? view0 : view1;
    if (!lm.present) continue;
    const std::vector<cv::Point2d> px = project_vertices(view, f.pose, f.s);
    for (int id = 0; id < kLandmarkCount; ++id) {
      const size_t ii = static_cast<size_t>(id);
      if (!lm.visible[ii] || (view == 1 && ignored2[ii])) continue;
      cv::Point2d p;
      if (vertex_of_landmark_[ii] >= 0) {
        p = px[static_cast<size_t>(vertex_of_landmark_[ii])];
      } else if (is_rigid[ii]) {
        p = project(model_.cameras[static_cast<size_t>(view)], apply_pose(f.pose, model_.rigid_model[ii]));
      } else {
        continue;
      }
      const cv::Point2d d = p - lm.points[ii];
      sum += d.dot(d);
    }
  }
  f.observations = observations;
  f.rms_px = std::sqrt(sum / observations);
  f.iterations = static_cast<int>(summary.iterations.size());
  *out = std::move(f);
  return Status::success();
}

}  // namespace facet::exporter
