// Step 9 — packing into FACET_talking_head (DESIGN.md "The asset"; asset.h).
#include "facet/exporter/packing.h"

#include <opencv2/imgproc.hpp>

#include "facet/format/gltf_io.h"
#include "facet/format/image_codec.h"
#include "facet/format/validate.h"

namespace facet::exporter {
namespace {

constexpr const char* kStep = "packing";

format::Camera to_format_camera(const ModelCamera& c, const std::string& name) {
  format::Camera f;
  f.name = name;
  f.image_width_px = static_cast<uint32_t>(c.intrinsics.width_px);
  f.image_height_px = static_cast<uint32_t>(c.intrinsics.height_px);
  f.fx_px = c.intrinsics.fx_px;
  f.fy_px = c.intrinsics.fy_px;
  f.cx_px = c.intrinsics.cx_px;
  f.cy_px = c.intrinsics.cy_px;
  f.distortion = c.intrinsics.distortion;
  for (int i = 0; i < 9; ++i) f.R[static_cast<size_t>(i)] = c.R.val[i];
  for (int i = 0; i < 3; ++i) f.t[static_cast<size_t>(i)] = c.t[i];
  return f;
}

}  // namespace

Status encode_image(const cv::Mat& img, const std::string& name, format::Image* out) {
  cv::Mat px;
  if (img.channels() == 3) cv::cvtColor(img, px, cv::COLOR_BGR2RGB);
  else px = img.clone();
  if (!px.isContinuous()) px = px.clone();
  format::Image im;
  im.name = name;
  im.mime_type = "image/png";
  im.width_px = static_cast<uint32_t>(px.cols);
  im.height_px = static_cast<uint32_t>(px.rows);
  im.channels = static_cast<uint32_t>(px.channels());
  const format::Error e = format::encode_png(px.ptr<uint8_t>(), im.width_px, im.height_px, im.channels, &im.encoded);
  if (!e.ok()) return Status::error(kStep, "PNG encoding of " + name + ": " + e.to_string());
  *out = std::move(im);
  return Status::success();
}

Status pack_asset(const TrainedSubject& s, format::Asset* out) {
  format::Asset a;
  a.subject.name = s.name;
  a.subject.language = s.language;
  a.subject.generator = s.generator;
  a.frame_rate_hz = s.frame_rate_hz;
  const uint32_t N = static_cast<uint32_t>(s.prototype_frames.size());
  const uint32_t K = static_cast<uint32_t>(s.pdm.mode_count());
  const uint32_t L = static_cast<uint32_t>(s.pdm.vertex_count());
  if (L != s.topology.vertices.size()) return Status::error(kStep, "PDM and mesh disagree in vertex count");
  if (s.prototypes[0].size() != N || s.prototypes[1].size() != N)
    return Status::error(kStep, "prototype images and frame list disagree");
  a.prototype_count = N;
  // Shape (eq. 4-8).
  a.shape.vertex_count = L;
  a.shape.mode_count = K;
  for (Eigen::Index i = 0; i < s.pdm.mean.size(); ++i) a.shape.mean.push_back(static_cast<float>(s.pdm.mean[i]));
  for (uint32_t k = 0; k < K; ++k)
    for (Eigen::Index i = 0; i < s.pdm.mean.size(); ++i)
      a.shape.modes.push_back(static_cast<float>(s.pdm.modes(i, k)));
  for (uint32_t k = 0; k < K; ++k) a.shape.eigenvalues.push_back(static_cast<float>(s.pdm.eigenvalues[k]));
  for (const auto& t : s.topology.triangles) a.shape.triangles.insert(a.shape.triangles.end(), t.begin(), t.end());
  for (const auto& v : s.topology.vertices) a.shape.landmark_ids.push_back(v.landmark);
  a.rigid = s.rigid;
  a.draco_rigid = s.draco_rigid;
  a.cameras[0] = to_format_camera(s.cameras[0], "frontal");
  a.cameras[1] = to_format_camera(s.cameras[1], "half_profile");
  for (size_t v = 0; v < 2; ++v) {
    const LayoutGeometry& lay = s.layouts[v];
    format::ViewLayout& fl = a.views[v];
    fl.width_px = static_cast<uint32_t>(lay.size.width);
    fl.height_px = static_cast<uint32_t>(lay.size.height);
    fl.origin_px = {lay.origin_px.x, lay.origin_px.y};
    fl.scale = lay.scale;
    for (const auto& p : lay.vertices_px) {
      fl.vertices_px.push_back(static_cast<float>(p.x));
      fl.vertices_px.push_back(static_cast<float>(p.y));
    }
    for (const auto& t : lay.triangles) fl.triangles.insert(fl.triangles.end(), t.begin(), t.end());
    const std::string vn = v == 0 ? "frontal" : "half_profile";
    Status st = encode_image(lay.mask, vn + "_mask", &fl.mask);
    if (!st.ok()) return st;
    for (uint32_t i = 0; i < N; ++i) {
      format::Image im;
      st = encode_image(s.prototypes[v][i], vn + "_prototype_" + std::to_string(i), &im);
      if (!st.ok()) return st;
      fl.prototypes.push_back(std::move(im));
    }
    st = encode_image(s.reference_frames[v], vn + "_reference", &fl.reference_frame);
    if (!st.ok()) return st;
    if (!s.background_frames[v].empty()) {
      st = encode_image(s.background_frames[v], vn + "_background", &fl.background_frame);
      if (!st.ok()) return st;
    }
  }
  for (uint32_t i = 0; i < N; ++i)
    for (uint32_t k = 0; k < K; ++k)
      a.prototype_shape_coefficients.push_back(static_cast<float>(s.pdm.coefficients(i, k)));
  a.prototype_frame_ids = s.prototype_frames;
  a.reference_prototype = s.reference_prototype;
  // Phonemes (section 4).
  const TrajectoryModel& tm = s.trajectory;
  format::PhonemeModel& pm = a.phonemes;
  pm.class_names = tm.table.class_names;
  pm.silence_class = tm.table.silence_class;
  pm.inventory = tm.table.inventory;
  pm.parameter_count = K + N;
  if (tm.means.cols() != static_cast<Eigen::Index>(K + N))
    return Status::error(kStep, "trajectory model has " + std::to_string(tm.means.cols()) +
                                    " parameters, expected " + std::to_string(K + N));
  for (Eigen::Index c = 0; c < tm.means.rows(); ++c)
    for (Eigen::Index d = 0; d < tm.means.cols(); ++d) {
      pm.means.push_back(static_cast<float>(tm.means(c, d)));
      pm.variances.push_back(static_cast<float>(tm.variances(c, d)));
    }
  pm.smoothness = static_cast<float>(tm.smoothness);
  pm.smoothness_order = tm.order;
  if (tm.smoothness_weights.size() > 0) {
    if (tm.smoothness_weights.size() != static_cast<Eigen::Index>(K + N))
      return Status::error(kStep, "trajectory model has the wrong number of smoothness weights");
    for (Eigen::Index d = 0; d < tm.smoothness_weights.size(); ++d)
      pm.smoothness_weights.push_back(static_cast<float>(tm.smoothness_weights[d]));
  }
  if (!tm.shape_covariances.empty()) {
    if (tm.shape_dimensions != K || tm.shape_covariances.size() != static_cast<size_t>(tm.means.rows()))
      return Status::error(kStep, "trajectory model's shape covariances do not match the model");
    for (const Eigen::MatrixXd& S : tm.shape_covariances)
      for (uint32_t i = 0; i < K; ++i)
        for (uint32_t j = 0; j < K; ++j) pm.shape_covariances.push_back(static_cast<float>(S(i, j)));
  }
  const DominanceModel& dm = s.dominance;
  if (dm.targets.size() > 0) {
    const Eigen::Index C = tm.means.rows();
    if (dm.targets.rows() != C || dm.targets.cols() != static_cast<Eigen::Index>(K + N) || dm.weights.rows() != C ||
        dm.weights.cols() != dm.targets.cols() || dm.timing.rows() != C || dm.timing.cols() != 3)
      return Status::error(kStep, "the dominance model does not match the phoneme classes");
    for (Eigen::Index c = 0; c < C; ++c) {
      for (Eigen::Index d = 0; d < dm.targets.cols(); ++d) {
        pm.dominance_targets.push_back(static_cast<float>(dm.targets(c, d)));
        pm.dominance_weights.push_back(static_cast<float>(dm.weights(c, d)));
      }
      for (int k = 0; k < 3; ++k) pm.dominance_timing.push_back(static_cast<float>(dm.timing(c, k)));
    }
  }
  const ShapeTextureModel& st = s.shape_texture;
  if (!st.empty()) {
    if (st.rows.cols() != static_cast<Eigen::Index>(K + N) || st.scale.size() != static_cast<Eigen::Index>(K) ||
        st.neighbours > st.rows.rows())
      return Status::error(kStep, "the texture by shape does not match the parameters");
    for (Eigen::Index r = 0; r < st.rows.rows(); ++r)
      for (Eigen::Index d = 0; d < st.rows.cols(); ++d) pm.shape_texture_table.push_back(static_cast<float>(st.rows(r, d)));
    for (Eigen::Index k = 0; k < st.scale.size(); ++k) pm.shape_texture_scale.push_back(static_cast<float>(st.scale(k)));
    pm.shape_texture_neighbours = static_cast<uint32_t>(st.neighbours);
    pm.shape_texture_blend = static_cast<float>(st.blend);
  }
  *out = std::move(a);
  return Status::success();
}

Status write_validated_asset(const format::Asset& asset, const std::string& path,
                             std::string* report_text) {
  const format::ValidationReport report = format::validate(asset);
  if (report_text) *report_text = report.to_text();
  if (!report.valid())
    return Status::error(kStep, "the asset does not validate; nothing written:\n" + report.to_text());
  const format::Error e = format::write_glb_file(asset, path);
  if (!e.ok()) return Status::error(kStep, "writing " + path + ": " + e.to_string());
  return Status::success();
}

}  // namespace facet::exporter
