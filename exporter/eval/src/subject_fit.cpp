// Fitting a corpus frame pair to a trained subject with the exporter's own fitting step (paper
// section 3, eq. 10-11), rebuilt from the asset (docs/quality.md, "Reconstruction").
#include "facet/eval/subject_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "facet/exporter/camera_model.h"
#include "facet/exporter/landmarks.h"
#include "facet/exporter/layout.h"
#include "facet/exporter/mesh_topology.h"
#include "facet/exporter/pdm.h"
#include "facet/exporter/shape_fit.h"
#include "facet/exporter/texture_fit.h"
#include "facet/exporter/triangulation.h"

namespace facet::eval {
namespace {

constexpr int kTextureFitStep = 2;   // the exporter's default texture_fit_step

cv::Mat subsample(const cv::Mat& img, int step) {
  cv::Mat out((img.rows + step - 1) / step, (img.cols + step - 1) / step, img.type());
  const size_t px = img.elemSize();
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) std::memcpy(out.ptr(y, x), img.ptr(y * step, x * step), px);
  return out;
}

cv::Mat image_of(const ImageView& v) {
  if (!v.pixels) return {};
  const int type = v.channels == 1 ? CV_8UC1 : CV_8UC3;
  return cv::Mat(static_cast<int>(v.height_px), static_cast<int>(v.width_px), type,
                 const_cast<uint8_t*>(v.pixels)).clone();
}

}  // namespace

exporter::ViewLandmarks view_landmarks(const exporter::FrameLandmarks& lm) {
  exporter::ViewLandmarks v;
  v.present = lm.points.size() == exporter::kIbugLandmarkCount;
  if (!v.present) return v;
  for (size_t i = 0; i < exporter::kIbugLandmarkCount; ++i) {
    v.points[i] = {lm.points[i].x_px, lm.points[i].y_px};
    v.visible[i] = lm.points[i].visible ? 1 : 0;
  }
  return v;
}

struct SubjectFitter::Impl {
  std::unique_ptr<exporter::ShapeFitter> shape;
  exporter::TextureBasis texture;
  std::array<exporter::LayoutGeometry, 2> layouts;
  std::array<cv::Mat, 2> sub_masks;
  Eigen::MatrixXd prototype_s;   // N x K
  int K = 0, N = 0;
};

SubjectFitter::SubjectFitter() = default;
SubjectFitter::~SubjectFitter() = default;
SubjectFitter::SubjectFitter(SubjectFitter&&) noexcept = default;
SubjectFitter& SubjectFitter::operator=(SubjectFitter&&) noexcept = default;

bool SubjectFitter::create(const format::Asset& asset, const Avatar& avatar, SubjectFitter* out, std::string* error,
                           double noise_px) {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  const format::ShapeModel& sm = asset.shape;
  const int L = static_cast<int>(sm.vertex_count), K = static_cast<int>(sm.mode_count);
  const int N = static_cast<int>(asset.prototype_count);
  if (!avatar.loaded()) return fail("the avatar is not loaded");
  if (L <= 0 || sm.mean.size() != 3u * L || sm.modes.size() != static_cast<size_t>(K) * 3 * L ||
      sm.eigenvalues.size() != static_cast<size_t>(K) || sm.landmark_ids.size() != static_cast<size_t>(L))
    return fail("the asset's shape model is inconsistent");
  if (asset.prototype_shape_coefficients.size() != static_cast<size_t>(N) * K)
    return fail("the asset's prototype shape coefficients are inconsistent");
  auto impl = std::make_unique<Impl>();
  impl->K = K;
  impl->N = N;

  exporter::ShapeFitModel fm;
  for (size_t v = 0; v < 2; ++v) fm.cameras[v] = model_camera(asset.cameras[v]);
  fm.pdm.mean.resize(3 * L);
  for (int i = 0; i < 3 * L; ++i) fm.pdm.mean[i] = sm.mean[static_cast<size_t>(i)];
  fm.pdm.modes.resize(3 * L, K);
  fm.pdm.eigenvalues.resize(K);
  for (int k = 0; k < K; ++k) {
    fm.pdm.eigenvalues[k] = sm.eigenvalues[static_cast<size_t>(k)];
    for (int i = 0; i < 3 * L; ++i) fm.pdm.modes(i, k) = sm.modes[static_cast<size_t>(k) * 3 * L + i];
  }
  fm.pdm.coefficients.resize(N, K);
  for (int p = 0; p < N; ++p)
    for (int k = 0; k < K; ++k)
      fm.pdm.coefficients(p, k) = asset.prototype_shape_coefficients[static_cast<size_t>(p) * K + k];
  impl->prototype_s = fm.pdm.coefficients;
  fm.topology.vertices.resize(static_cast<size_t>(L));
  for (int v = 0; v < L; ++v) {
    const int id = sm.landmark_ids[static_cast<size_t>(v)];
    fm.topology.vertices[static_cast<size_t>(v)].landmark = id;
    if (id >= 0) fm.topology.vertices[static_cast<size_t>(v)].combination = {{id, 1.0}};
  }
  for (size_t t = 0; t + 2 < sm.triangles.size(); t += 3)
    fm.topology.triangles.push_back({sm.triangles[t], sm.triangles[t + 1], sm.triangles[t + 2]});
  // Rigid landmarks: those the rigid part carries (their model-space reference positions).
  std::vector<uint8_t> have(exporter::kLandmarkCount, 0);
  for (size_t v = 0; v < asset.rigid.landmark_ids.size() && 3 * v + 2 < asset.rigid.positions.size(); ++v) {
    const int id = asset.rigid.landmark_ids[v];
    if (id < 0 || id >= exporter::kLandmarkCount) continue;
    fm.rigid_model[static_cast<size_t>(id)] = {asset.rigid.positions[3 * v], asset.rigid.positions[3 * v + 1],
                                               asset.rigid.positions[3 * v + 2]};
    have[static_cast<size_t>(id)] = 1;
  }
  for (int id : exporter::default_landmark_set().rigid)
    if (have[static_cast<size_t>(id)]) fm.rigid_ids.push_back(id);
  if (fm.rigid_ids.size() < 4) return fail("the asset's rigid part names fewer than 4 rigid landmarks");
  fm.prior_weight = exporter::fit_prior_weight_px(fm.prior_weight, noise_px);
  fm.huber_px = exporter::fit_huber_px(fm.huber_px, noise_px);
  impl->shape = std::make_unique<exporter::ShapeFitter>(fm);

  // Layouts exactly as the exporter builds them (make_layout over the mean mesh in capture pixels).
  std::array<std::vector<cv::Mat>, 2> protos;
  for (uint32_t v = 0; v < 2; ++v) {
    const format::ViewLayout& vl = asset.views[v];
    std::vector<cv::Point2d> mesh_px;
    for (size_t i = 0; 2 * i + 1 < vl.vertices_px.size(); ++i)
      mesh_px.emplace_back(vl.origin_px[0] + vl.scale * vl.vertices_px[2 * i],
                           vl.origin_px[1] + vl.scale * vl.vertices_px[2 * i + 1]);
    if (mesh_px.size() != static_cast<size_t>(L)) return fail("layout " + std::to_string(v) + " has the wrong vertex count");
    std::vector<std::array<uint32_t, 3>> tris;
    for (size_t t = 0; t + 2 < vl.triangles.size(); t += 3) tris.push_back({vl.triangles[t], vl.triangles[t + 1], vl.triangles[t + 2]});
    impl->layouts[v] = exporter::make_layout(mesh_px, tris, cv::Size(static_cast<int>(vl.width_px), static_cast<int>(vl.height_px)));
    for (int p = 0; p < N; ++p) {
      const cv::Mat img = image_of(avatar.prototype_image(v, static_cast<uint32_t>(p)));
      if (img.empty()) return fail("prototype " + std::to_string(p) + " of view " + std::to_string(v) + " is missing");
      protos[v].push_back(subsample(img, kTextureFitStep));
    }
    const cv::Mat mask = image_of(avatar.mask_image(v));
    if (mask.empty()) return fail("the mask of view " + std::to_string(v) + " is missing");
    impl->sub_masks[v] = subsample(mask, kTextureFitStep);
  }
  impl->texture = exporter::TextureBasis(protos, impl->sub_masks);
  out->impl_ = std::move(impl);
  return true;
}

bool SubjectFitter::fit(const exporter::FrameLandmarks& view0, const exporter::FrameLandmarks& view1,
                        const cv::Mat& rgb0, const cv::Mat& rgb1, FrameFit* out, std::string* error) const {
  const Impl& m = *impl_;
  exporter::ShapeFit shape;
  // The outer jaw contour of the half-profile view is a silhouette, not the points the frontal view
  // marks (the exporter finds them off the epipolar lines too): the rigid contour points are left
  // out of view 2.
  exporter::ViewLandmarks lm1 = view_landmarks(view1);
  for (int id : {0, 1, 2, 3, 13, 14, 15, 16}) lm1.visible[static_cast<size_t>(id)] = 0;
  const exporter::Status st = m.shape->fit(view_landmarks(view0), lm1, nullptr, &shape);
  if (!st.ok()) {
    if (error) *error = st.to_string();
    return false;
  }
  // Texture start: the prototype nearest in Mahalanobis PDM distance (section 3).
  Eigen::VectorXd start = Eigen::VectorXd::Zero(m.N);
  int best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (int p = 0; p < m.N; ++p) {
    const double d = exporter::PointDistributionModel::mahalanobis(shape.s, m.prototype_s.row(p).transpose());
    if (d < bd) {
      bd = d;
      best = p;
    }
  }
  start[best] = 1;
  std::array<cv::Mat, 2> frames;
  for (int v = 0; v < 2; ++v)
    frames[static_cast<size_t>(v)] = exporter::warp_to_layout_subsampled(
        m.layouts[static_cast<size_t>(v)], v == 0 ? rgb0 : rgb1, m.shape->project_vertices(v, shape.pose, shape.s),
        kTextureFitStep);
  Eigen::VectorXd t;
  out->texture_rms = m.texture.solve(frames, start, &t);
  out->pose = shape.pose;
  out->landmark_rms_px = shape.rms_px;
  out->parameters.assign(static_cast<size_t>(m.K + m.N), 0.0f);
  for (int k = 0; k < m.K; ++k) out->parameters[static_cast<size_t>(k)] = static_cast<float>(shape.s[k]);
  for (int p = 0; p < m.N; ++p) out->parameters[static_cast<size_t>(m.K + p)] = static_cast<float>(t[p]);
  // Per view: the best blend against the frame in the layout, weighted by the mask.
  for (int v = 0; v < 2; ++v) {
    const cv::Mat blend = m.texture.blend(v, t);
    const cv::Mat& f = frames[static_cast<size_t>(v)];
    const cv::Mat& w = m.sub_masks[static_cast<size_t>(v)];
    double sum = 0, wsum = 0;
    if (blend.size() == f.size() && w.size() == f.size())
      for (int y = 0; y < f.rows; ++y)
        for (int x = 0; x < f.cols; ++x) {
          const double ww = w.at<uint8_t>(y, x) / 255.0;
          if (ww <= 0) continue;
          const cv::Vec3b a = f.at<cv::Vec3b>(y, x), b = blend.at<cv::Vec3b>(y, x);
          for (int c = 0; c < 3; ++c) sum += ww * (a[c] - b[c]) * (a[c] - b[c]);
          wsum += 3 * ww;
        }
    const double mse = wsum > 0 ? sum / wsum : std::numeric_limits<double>::quiet_NaN();
    out->layout_psnr_db[static_cast<size_t>(v)] = mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 100.0;
  }
  return true;
}

const exporter::ShapeFitModel& SubjectFitter::shape_model() const { return impl_->shape->model(); }

cv::Mat SubjectFitter::frame_to_layout(uint32_t view, const FrameFit& fit, const cv::Mat& rgb) const {
  return exporter::warp_to_layout(impl_->layouts[view], rgb, project_vertices(view, fit));
}

std::vector<cv::Point2d> SubjectFitter::project_vertices(uint32_t view, const FrameFit& fit) const {
  Eigen::VectorXd s(impl_->K);
  for (int k = 0; k < impl_->K; ++k) s[k] = fit.parameters[static_cast<size_t>(k)];
  return impl_->shape->project_vertices(static_cast<int>(view), fit.pose, s);
}

Camera posed_camera(const Camera& cam, const std::array<double, 6>& pose) {
  cv::Matx33d Rp;
  cv::Rodrigues(cv::Vec3d(pose[0], pose[1], pose[2]), Rp);
  const cv::Matx33d Rc(cam.R.data());
  const cv::Matx33d R = Rc * Rp;
  const cv::Vec3d t = Rc * cv::Vec3d(pose[3], pose[4], pose[5]) + cv::Vec3d(cam.t[0], cam.t[1], cam.t[2]);
  Camera out = cam;
  for (int i = 0; i < 9; ++i) out.R[static_cast<size_t>(i)] = R.val[i];
  for (int i = 0; i < 3; ++i) out.t[static_cast<size_t>(i)] = t[i];
  return out;
}

exporter::ModelCamera model_camera(const format::Camera& c) {
  exporter::ModelCamera m;
  m.intrinsics.width_px = static_cast<int>(c.image_width_px);
  m.intrinsics.height_px = static_cast<int>(c.image_height_px);
  m.intrinsics.fx_px = c.fx_px;
  m.intrinsics.fy_px = c.fy_px;
  m.intrinsics.cx_px = c.cx_px;
  m.intrinsics.cy_px = c.cy_px;
  m.intrinsics.distortion = c.distortion;
  m.R = cv::Matx33d(c.R.data());
  m.t = cv::Vec3d(c.t[0], c.t[1], c.t[2]);
  return m;
}

double landmark_noise_px(const format::Asset& asset, const std::vector<std::array<exporter::ViewLandmarks, 2>>& frames) {
  // The rig: view 2's camera relative to view 1's (R = R2 R1^T, T = t2 - R t1).
  const exporter::ModelCamera c0 = model_camera(asset.cameras[0]), c1 = model_camera(asset.cameras[1]);
  exporter::StereoRig rig;
  rig.views = {c0.intrinsics, c1.intrinsics};
  rig.R = c1.R * c0.R.t();
  rig.T = c1.t - rig.R * c0.t;
  std::vector<const std::array<exporter::ViewLandmarks, 2>*> ptrs;
  for (const auto& f : frames) ptrs.push_back(&f);
  return exporter::landmark_noise_px(exporter::typical_epipolar_distance_px(exporter::landmark_epipolar_medians(rig, ptrs)));
}

}  // namespace facet::eval
