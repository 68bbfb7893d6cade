// write_glb: packs an Asset into a .glb following the FACET_talking_head specification
// (docs/extensions/FACET_talking_head/README.md): face mesh with one POSITION morph target per
// mode (u_k * sqrt(lambda_k)), rigid mesh, images in buffer views, cameras on nodes, and the root
// extension that references accessors for all bulk arrays.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "draco_rigid.h"
#include "facet/format/gltf_io.h"
#include "glb_container.h"
#include "gltf_schema.h"

namespace facet::format {
namespace {

using nlohmann::json;
using namespace detail;

// Collects the BIN chunk, buffer views and accessors. Every buffer view starts 4-byte aligned.
class BinBuilder {
 public:
  std::vector<uint8_t> bin;
  json views = json::array();
  json accessors = json::array();

  int add_view(const void* data, size_t bytes, int target) {
    bin.resize((bin.size() + 3) & ~size_t{3}, 0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (target != 0) v["target"] = target;
    const auto* p = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), p, p + bytes);
    views.push_back(std::move(v));
    return static_cast<int>(views.size() - 1);
  }

  // Float accessor of `components` per element; min/max per component when asked.
  int add_floats(const float* v, size_t count, int components, const char* type, int target, bool min_max) {
    const int view = add_view(v, count * static_cast<size_t>(components) * sizeof(float), target);
    json a = {{"bufferView", view}, {"componentType", kFloat}, {"count", count}, {"type", type}};
    if (min_max) add_min_max(&a, v, count, components);
    accessors.push_back(std::move(a));
    return static_cast<int>(accessors.size() - 1);
  }

  // Index-like data: unsigned short when every value fits, else unsigned int.
  int add_indices(const std::vector<uint32_t>& idx, int target) {
    const uint32_t mx = idx.empty() ? 0 : *std::max_element(idx.begin(), idx.end());
    int view;
    int ct;
    if (mx < 65535) {
      std::vector<uint16_t> s(idx.begin(), idx.end());
      view = add_view(s.data(), s.size() * 2, target);
      ct = kUnsignedShort;
    } else {
      view = add_view(idx.data(), idx.size() * 4, target);
      ct = kUnsignedInt;
    }
    accessors.push_back({{"bufferView", view}, {"componentType", ct}, {"count", idx.size()}, {"type", "SCALAR"}});
    return static_cast<int>(accessors.size() - 1);
  }

  int add_shorts(const std::vector<int32_t>& v) {
    std::vector<int16_t> s(v.begin(), v.end());
    const int view = add_view(s.data(), s.size() * 2, 0);
    accessors.push_back({{"bufferView", view}, {"componentType", kShort}, {"count", s.size()}, {"type", "SCALAR"}});
    return static_cast<int>(accessors.size() - 1);
  }

  static void add_min_max(json* a, const float* v, size_t count, int components) {
    json mn = json::array(), mx = json::array();
    for (int c = 0; c < components; ++c) {
      float lo = std::numeric_limits<float>::infinity(), hi = -lo;
      for (size_t i = 0; i < count; ++i) {
        lo = std::min(lo, v[i * static_cast<size_t>(components) + static_cast<size_t>(c)]);
        hi = std::max(hi, v[i * static_cast<size_t>(components) + static_cast<size_t>(c)]);
      }
      mn.push_back(static_cast<double>(lo));
      mx.push_back(static_cast<double>(hi));
    }
    (*a)["min"] = std::move(mn);
    (*a)["max"] = std::move(mx);
  }
};

bool all_finite(const std::vector<float>& v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

Error count_error(const std::string& what, size_t got, size_t want) {
  return Error::make(ErrorCode::kCountMismatch, what + " has " + std::to_string(got) + " values, expected " + std::to_string(want));
}

// The sizes write_glb relies on (everything else is validate()'s business).
Error check_writable(const Asset& a) {
  const ShapeModel& s = a.shape;
  const size_t L = s.vertex_count, K = s.mode_count, N = a.prototype_count;
  if (L == 0) return Error::make(ErrorCode::kInvalidArgument, "shape.vertex_count is 0");
  if (L > kMaxVertices || K > kMaxModes || N > kMaxPrototypes)
    return Error::make(ErrorCode::kLimitExceeded, "vertex, mode or prototype count beyond the library's limits");
  if (s.mean.size() != 3 * L) return count_error("shape.mean", s.mean.size(), 3 * L);
  if (s.modes.size() != K * 3 * L) return count_error("shape.modes", s.modes.size(), K * 3 * L);
  if (s.eigenvalues.size() != K) return count_error("shape.eigenvalues", s.eigenvalues.size(), K);
  if (s.landmark_ids.size() != L) return count_error("shape.landmark_ids", s.landmark_ids.size(), L);
  if (s.triangles.empty() || s.triangles.size() % 3 != 0)
    return Error::make(ErrorCode::kCountMismatch, "shape.triangles must hold a positive multiple of 3 indices");
  const RigidPart& r = a.rigid;
  const size_t R = r.positions.size() / 3;
  if (r.positions.size() % 3 != 0) return Error::make(ErrorCode::kCountMismatch, "rigid.positions is not a multiple of 3");
  if (R > kMaxVertices) return Error::make(ErrorCode::kLimitExceeded, "rigid vertex count beyond the limit");
  if (R > 0) {
    if (r.uv0.size() != 2 * R) return count_error("rigid.uv0", r.uv0.size(), 2 * R);
    if (r.uv1.size() != 2 * R) return count_error("rigid.uv1", r.uv1.size(), 2 * R);
    if (r.landmark_ids.size() != R) return count_error("rigid.landmark_ids", r.landmark_ids.size(), R);
    if (r.triangles.empty() || r.triangles.size() % 3 != 0)
      return Error::make(ErrorCode::kCountMismatch, "rigid.triangles must hold a positive multiple of 3 indices");
    for (uint32_t i : r.triangles)
      if (i >= R) return Error::make(ErrorCode::kIndexOutOfRange, "rigid.triangles index " + std::to_string(i) + " >= vertex count");
  }
  for (uint32_t i : s.triangles)
    if (i >= L) return Error::make(ErrorCode::kIndexOutOfRange, "shape.triangles index " + std::to_string(i) + " >= vertex count");
  for (int vi = 0; vi < 2; ++vi) {
    const ViewLayout& v = a.views[static_cast<size_t>(vi)];
    const std::string name = "views[" + std::to_string(vi) + "]";
    if (v.vertices_px.size() != 2 * L) return count_error(name + ".vertices_px", v.vertices_px.size(), 2 * L);
    if (v.triangles.size() % 3 != 0) return Error::make(ErrorCode::kCountMismatch, name + ".triangles is not a multiple of 3");
    if (v.prototypes.size() != N) return count_error(name + ".prototypes", v.prototypes.size(), N);
    if (!all_finite(v.vertices_px)) return Error::make(ErrorCode::kNonFinite, name + ".vertices_px holds NaN or infinity");
    if (!std::isfinite(v.scale) || !std::isfinite(v.origin_px[0]) || !std::isfinite(v.origin_px[1]))
      return Error::make(ErrorCode::kNonFinite, name + " origin or scale is not finite");
    for (uint32_t i : v.triangles)
      if (i >= L) return Error::make(ErrorCode::kIndexOutOfRange, name + ".triangles index " + std::to_string(i) + " >= vertex count");
  }
  if (a.prototype_shape_coefficients.size() != N * K)
    return count_error("prototype_shape_coefficients", a.prototype_shape_coefficients.size(), N * K);
  if (a.prototype_frame_ids.size() != N) return count_error("prototype_frame_ids", a.prototype_frame_ids.size(), N);
  const PhonemeModel& p = a.phonemes;
  const size_t C = p.class_names.size(), D = p.parameter_count;
  if (C > kMaxPhonemeClasses) return Error::make(ErrorCode::kLimitExceeded, "too many phoneme classes");
  if (p.means.size() != C * D) return count_error("phonemes.means", p.means.size(), C * D);
  if (p.variances.size() != C * D) return count_error("phonemes.variances", p.variances.size(), C * D);
  for (const auto* v : {&s.mean, &s.modes, &s.eigenvalues, &r.positions, &r.uv0, &r.uv1, &a.prototype_shape_coefficients,
                        &p.means, &p.variances}) {
    if (!all_finite(*v)) return Error::make(ErrorCode::kNonFinite, "numeric data holds NaN or infinity");
  }
  if (!std::isfinite(a.frame_rate_hz) || !std::isfinite(p.smoothness))
    return Error::make(ErrorCode::kNonFinite, "frame rate or smoothness is not finite");
  for (float w : p.smoothness_weights)
    if (!std::isfinite(w)) return Error::make(ErrorCode::kNonFinite, "a smoothness weight is not finite");
  for (float w : p.shape_covariances)
    if (!std::isfinite(w)) return Error::make(ErrorCode::kNonFinite, "a shape covariance is not finite");
  if (!p.dominance_targets.empty() || !p.dominance_weights.empty() || !p.dominance_timing.empty()) {
    if (p.dominance_targets.size() != C * D) return count_error("phonemes.dominance_targets", p.dominance_targets.size(), C * D);
    if (p.dominance_weights.size() != C * D) return count_error("phonemes.dominance_weights", p.dominance_weights.size(), C * D);
    if (p.dominance_timing.size() != C * 3) return count_error("phonemes.dominance_timing", p.dominance_timing.size(), C * 3);
    for (const auto* v : {&p.dominance_targets, &p.dominance_weights, &p.dominance_timing})
      if (!all_finite(*v)) return Error::make(ErrorCode::kNonFinite, "the dominance model holds NaN or infinity");
  }
  if (!p.shape_texture_table.empty() || !p.shape_texture_scale.empty() || p.shape_texture_neighbours != 0) {
    const size_t K = s.mode_count;
    if (D == 0 || K == 0 || K >= D || p.shape_texture_table.empty() || p.shape_texture_table.size() % D != 0)
      return count_error("phonemes.shape_texture_table", p.shape_texture_table.size(), D);
    const size_t R = p.shape_texture_table.size() / D;
    if (R > kMaxShapeTextureRows) return Error::make(ErrorCode::kLimitExceeded, "too many texture-by-shape rows");
    if (p.shape_texture_scale.size() != K) return count_error("phonemes.shape_texture_scale", p.shape_texture_scale.size(), K);
    if (!all_finite(p.shape_texture_table) || !all_finite(p.shape_texture_scale) || !std::isfinite(p.shape_texture_blend))
      return Error::make(ErrorCode::kNonFinite, "the texture by shape holds NaN or infinity");
    for (float v : p.shape_texture_scale)
      if (!(v > 0)) return Error::make(ErrorCode::kInvalidArgument, "the texture by shape's scale must be > 0");
    if (p.shape_texture_neighbours < 1 || p.shape_texture_neighbours > R)
      return Error::make(ErrorCode::kInvalidArgument, "the texture by shape needs 1 <= neighbours <= rows");
    if (!(p.shape_texture_blend >= 0 && p.shape_texture_blend <= 1))
      return Error::make(ErrorCode::kInvalidArgument, "the texture by shape's blend must lie in [0, 1]");
  }
  for (const Camera& c : a.cameras) {
    bool ok = std::isfinite(c.fx_px) && std::isfinite(c.fy_px) && std::isfinite(c.cx_px) && std::isfinite(c.cy_px);
    for (double d : c.distortion) ok = ok && std::isfinite(d);
    for (double d : c.R) ok = ok && std::isfinite(d);
    for (double d : c.t) ok = ok && std::isfinite(d);
    if (!ok) return Error::make(ErrorCode::kNonFinite, "camera '" + c.name + "' holds NaN or infinity");
    if (!(c.fx_px > 0) || !(c.fy_px > 0) || c.image_width_px == 0 || c.image_height_px == 0)
      return Error::make(ErrorCode::kInvalidArgument, "camera '" + c.name + "' needs positive focal lengths and image size");
  }
  return {};
}

// Rotation matrix (row-major) to a unit quaternion (x, y, z, w).
std::array<double, 4> quaternion_from_matrix(const double m[9]) {
  std::array<double, 4> q{};
  const double tr = m[0] + m[4] + m[8];
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    q = {(m[7] - m[5]) / s, (m[2] - m[6]) / s, (m[3] - m[1]) / s, 0.25 * s};
  } else if (m[0] > m[4] && m[0] > m[8]) {
    const double s = std::sqrt(1.0 + m[0] - m[4] - m[8]) * 2;
    q = {0.25 * s, (m[1] + m[3]) / s, (m[2] + m[6]) / s, (m[7] - m[5]) / s};
  } else if (m[4] > m[8]) {
    const double s = std::sqrt(1.0 + m[4] - m[0] - m[8]) * 2;
    q = {(m[1] + m[3]) / s, 0.25 * s, (m[5] + m[7]) / s, (m[2] - m[6]) / s};
  } else {
    const double s = std::sqrt(1.0 + m[8] - m[0] - m[4]) * 2;
    q = {(m[2] + m[6]) / s, (m[5] + m[7]) / s, 0.25 * s, (m[3] - m[1]) / s};
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& c : q) c /= n;
  return q;
}

// glTF node of a capture camera. OpenCV camera axes are glTF camera axes with Y and Z flipped
// (F = diag(1,-1,-1)); world-from-glTF-camera = R^T F, camera centre C = -R^T t.
json camera_node(const Camera& c, int camera_index) {
  const auto& R = c.R;
  double m[9];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double f = j == 0 ? 1.0 : -1.0;
      m[i * 3 + j] = R[static_cast<size_t>(j * 3 + i)] * f;  // (R^T)_ij * F_jj
    }
  }
  // Orthonormalize (Gram-Schmidt on columns) so the quaternion is exact for a near-rotation.
  const auto q = quaternion_from_matrix(m);
  json tr = json::array();
  for (int i = 0; i < 3; ++i)
    tr.push_back(-(R[static_cast<size_t>(i)] * c.t[0] + R[static_cast<size_t>(3 + i)] * c.t[1] + R[static_cast<size_t>(6 + i)] * c.t[2]));
  return {{"name", c.name}, {"camera", camera_index}, {"rotation", {q[0], q[1], q[2], q[3]}}, {"translation", tr}};
}

json camera_object(const Camera& c) {
  const double yfov = 2.0 * std::atan(0.5 * c.image_height_px / c.fy_px);
  const double aspect = (c.image_width_px / c.fx_px) / (c.image_height_px / c.fy_px);
  return {{"name", c.name}, {"type", "perspective"},
          {"perspective", {{"yfov", yfov}, {"aspectRatio", aspect}, {"znear", 0.01}, {"zfar", 100.0}}}};
}

json camera_ext(const Camera& c, int node) {
  json j = {{"node", node},
            {"imageSize", {c.image_width_px, c.image_height_px}},
            {"focalLength", {c.fx_px, c.fy_px}},
            {"principalPoint", {c.cx_px, c.cy_px}},
            {"distortion", json::array()},
            {"rotation", json::array()},
            {"translation", {c.t[0], c.t[1], c.t[2]}}};
  for (double d : c.distortion) j["distortion"].push_back(d);
  for (double d : c.R) j["rotation"].push_back(d);
  return j;
}

}  // namespace

Error write_glb(const Asset& a, std::vector<uint8_t>* out) {
  if (out == nullptr) return Error::make(ErrorCode::kInvalidArgument, "out is null");
  out->clear();
  Error err = check_writable(a);
  if (!err.ok()) return err;
  json other_ext = json::object();
  if (!a.other_extensions_json.empty()) {
    other_ext = json::parse(a.other_extensions_json, nullptr, false);
    if (!other_ext.is_object() || other_ext.contains(kExtensionName))
      return Error::make(ErrorCode::kInvalidArgument, "other_extensions_json must be a JSON object without FACET_talking_head");
  }
  if (a.reference_prototype >= a.prototype_count)
    return Error::make(ErrorCode::kIndexOutOfRange, "reference_prototype >= prototype_count");

  const ShapeModel& s = a.shape;
  const size_t L = s.vertex_count, K = s.mode_count, N = a.prototype_count;
  BinBuilder b;
  json images = json::array();
  auto add_image = [&](const Image& img) {
    const int view = b.add_view(img.encoded.data(), img.encoded.size(), 0);
    images.push_back({{"name", img.name}, {"mimeType", img.mime_type}, {"bufferView", view}});
    return static_cast<int>(images.size() - 1);
  };
  auto image_ref = [](const Image& img, int index) {
    return json{{"image", index}, {"width", img.width_px}, {"height", img.height_px}, {"channels", img.channels}};
  };

  // --- Face mesh (mesh 0): mean, UVs into both layouts, morph targets. ---
  const int pos = b.add_floats(s.mean.data(), L, 3, "VEC3", kArrayBuffer, true);
  std::vector<float> uv[2];
  for (int vi = 0; vi < 2; ++vi) {
    const ViewLayout& v = a.views[static_cast<size_t>(vi)];
    uv[vi].resize(2 * L);
    for (size_t i = 0; i < L; ++i) {
      uv[vi][2 * i] = v.vertices_px[2 * i] / static_cast<float>(std::max<uint32_t>(v.width_px, 1));
      uv[vi][2 * i + 1] = v.vertices_px[2 * i + 1] / static_cast<float>(std::max<uint32_t>(v.height_px, 1));
    }
  }
  const int uv0 = b.add_floats(uv[0].data(), L, 2, "VEC2", kArrayBuffer, false);
  const int uv1 = b.add_floats(uv[1].data(), L, 2, "VEC2", kArrayBuffer, false);
  const int face_idx = b.add_indices(s.triangles, kElementArrayBuffer);
  json targets = json::array(), target_names = json::array(), weights = json::array();
  std::vector<float> disp(3 * L);
  for (size_t k = 0; k < K; ++k) {
    const float sd = std::sqrt(std::max(s.eigenvalues[k], 0.0f));
    for (size_t j = 0; j < 3 * L; ++j) disp[j] = s.modes[k * 3 * L + j] * sd;
    targets.push_back({{"POSITION", b.add_floats(disp.data(), L, 3, "VEC3", kArrayBuffer, true)}});
    target_names.push_back("mode_" + std::to_string(k));
    weights.push_back(0.0);
  }
  json face_prim = {{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}}},
                    {"indices", face_idx}, {"material", 0}, {"mode", 4}};
  if (K > 0) face_prim["targets"] = targets;
  json face_mesh = {{"name", "face"}, {"primitives", json::array({face_prim})}};
  if (K > 0) {
    face_mesh["weights"] = weights;
    face_mesh["extras"] = {{"targetNames", target_names}};
  }
  json meshes = json::array({face_mesh});

  // --- Rigid mesh (mesh 1), optionally Draco compressed. ---
  const RigidPart& r = a.rigid;
  const size_t R = r.positions.size() / 3;
  bool use_draco = false;
  if (R > 0) {
    json prim;
    if (a.draco_rigid) {
      std::vector<uint8_t> draco;
      DracoRigidIds ids;
      err = draco_encode_rigid(r, &draco, &ids);
      if (!err.ok()) return err;
      const int view = b.add_view(draco.data(), draco.size(), 0);
      json pa = {{"componentType", kFloat}, {"count", R}, {"type", "VEC3"}};
      BinBuilder::add_min_max(&pa, r.positions.data(), R, 3);
      b.accessors.push_back(pa);
      const int p_acc = static_cast<int>(b.accessors.size() - 1);
      b.accessors.push_back({{"componentType", kFloat}, {"count", R}, {"type", "VEC2"}});
      const int t0 = static_cast<int>(b.accessors.size() - 1);
      b.accessors.push_back({{"componentType", kFloat}, {"count", R}, {"type", "VEC2"}});
      const int t1 = static_cast<int>(b.accessors.size() - 1);
      const uint32_t mx = *std::max_element(r.triangles.begin(), r.triangles.end());
      b.accessors.push_back({{"componentType", mx < 65535 ? kUnsignedShort : kUnsignedInt}, {"count", r.triangles.size()}, {"type", "SCALAR"}});
      const int ix = static_cast<int>(b.accessors.size() - 1);
      prim = {{"attributes", {{"POSITION", p_acc}, {"TEXCOORD_0", t0}, {"TEXCOORD_1", t1}}},
              {"indices", ix}, {"material", 1}, {"mode", 4},
              {"extensions", {{kDracoExtension, {{"bufferView", view},
                                                 {"attributes", {{"POSITION", ids.position}, {"TEXCOORD_0", ids.texcoord0},
                                                                 {"TEXCOORD_1", ids.texcoord1}}}}}}}};
      use_draco = true;
    } else {
      const int p_acc = b.add_floats(r.positions.data(), R, 3, "VEC3", kArrayBuffer, true);
      const int t0 = b.add_floats(r.uv0.data(), R, 2, "VEC2", kArrayBuffer, false);
      const int t1 = b.add_floats(r.uv1.data(), R, 2, "VEC2", kArrayBuffer, false);
      const int ix = b.add_indices(r.triangles, kElementArrayBuffer);
      prim = {{"attributes", {{"POSITION", p_acc}, {"TEXCOORD_0", t0}, {"TEXCOORD_1", t1}}},
              {"indices", ix}, {"material", 1}, {"mode", 4}};
    }
    meshes.push_back({{"name", "rigid"}, {"primitives", json::array({prim})}});
  }

  // --- Extension-only bulk data. ---
  json shape_ext = {{"vertexCount", L}, {"modeCount", K}};
  if (K > 0) {
    shape_ext["modes"] = b.add_floats(s.modes.data(), K * L, 3, "VEC3", 0, false);
    shape_ext["eigenvalues"] = b.add_floats(s.eigenvalues.data(), K, 1, "SCALAR", 0, false);
  }
  shape_ext["landmarkIds"] = b.add_shorts(s.landmark_ids);
  json rigid_ext = json::object();
  if (R > 0) rigid_ext["landmarkIds"] = b.add_shorts(r.landmark_ids);

  // --- Images: view 0 prototypes, view 1 prototypes, masks, reference frames. ---
  json views_ext = json::array();
  std::array<json, 2> proto_refs{json::array(), json::array()};
  for (size_t vi = 0; vi < 2; ++vi)
    for (size_t p = 0; p < N; ++p) proto_refs[vi].push_back(image_ref(a.views[vi].prototypes[p], add_image(a.views[vi].prototypes[p])));
  std::array<json, 2> mask_refs, frame_refs;
  for (size_t vi = 0; vi < 2; ++vi) mask_refs[vi] = image_ref(a.views[vi].mask, add_image(a.views[vi].mask));
  for (size_t vi = 0; vi < 2; ++vi) frame_refs[vi] = image_ref(a.views[vi].reference_frame, add_image(a.views[vi].reference_frame));
  for (size_t vi = 0; vi < 2; ++vi) {
    const ViewLayout& v = a.views[vi];
    json vj = {{"camera", vi},
               {"texcoord", vi},
               {"size", {v.width_px, v.height_px}},
               {"origin", {v.origin_px[0], v.origin_px[1]}},
               {"scale", v.scale},
               {"vertices", b.add_floats(v.vertices_px.data(), L, 2, "VEC2", 0, false)},
               {"mask", mask_refs[vi]},
               {"prototypes", proto_refs[vi]},
               {"referenceFrame", frame_refs[vi]}};
    if (!v.triangles.empty()) vj["triangles"] = b.add_indices(v.triangles, 0);
    if (!v.background_frame.encoded.empty())
      vj["backgroundFrame"] = image_ref(v.background_frame, add_image(v.background_frame));
    views_ext.push_back(std::move(vj));
  }
  json protos_ext = {{"count", N}, {"reference", a.reference_prototype}, {"frameIds", a.prototype_frame_ids}};
  if (N * K > 0) protos_ext["shapeCoefficients"] = b.add_floats(a.prototype_shape_coefficients.data(), N * K, 1, "SCALAR", 0, false);
  const PhonemeModel& ph = a.phonemes;
  json inventory = json::array();
  for (const auto& e : ph.inventory) inventory.push_back({{"symbol", e.first}, {"class", e.second}});
  json phon_ext = {{"classes", ph.class_names}, {"silenceClass", ph.silence_class}, {"inventory", inventory},
                   {"parameterCount", ph.parameter_count}, {"smoothness", static_cast<double>(ph.smoothness)},
                   {"smoothnessOrder", ph.smoothness_order}};
  if (!ph.means.empty()) {
    phon_ext["means"] = b.add_floats(ph.means.data(), ph.means.size(), 1, "SCALAR", 0, false);
    phon_ext["variances"] = b.add_floats(ph.variances.data(), ph.variances.size(), 1, "SCALAR", 0, false);
  }
  if (!ph.smoothness_weights.empty())
    phon_ext["smoothnessWeights"] =
        b.add_floats(ph.smoothness_weights.data(), ph.smoothness_weights.size(), 1, "SCALAR", 0, false);
  if (!ph.shape_covariances.empty())
    phon_ext["shapeCovariances"] =
        b.add_floats(ph.shape_covariances.data(), ph.shape_covariances.size(), 1, "SCALAR", 0, false);

  if (!ph.dominance_targets.empty()) {
    phon_ext["dominanceTargets"] =
        b.add_floats(ph.dominance_targets.data(), ph.dominance_targets.size(), 1, "SCALAR", 0, false);
    phon_ext["dominanceWeights"] =
        b.add_floats(ph.dominance_weights.data(), ph.dominance_weights.size(), 1, "SCALAR", 0, false);
    phon_ext["dominanceTiming"] =
        b.add_floats(ph.dominance_timing.data(), ph.dominance_timing.size(), 1, "SCALAR", 0, false);
  }
  if (!ph.shape_texture_table.empty()) {
    phon_ext["shapeTexture"] = {
        {"rows", ph.shape_texture_table.size() / ph.parameter_count},
        {"table", b.add_floats(ph.shape_texture_table.data(), ph.shape_texture_table.size(), 1, "SCALAR", 0, false)},
        {"scale", b.add_floats(ph.shape_texture_scale.data(), ph.shape_texture_scale.size(), 1, "SCALAR", 0, false)},
        {"neighbours", ph.shape_texture_neighbours},
        {"blend", static_cast<double>(ph.shape_texture_blend)}};
  }

  // --- Nodes, cameras, materials. ---
  json nodes = json::array({{{"name", "face"}, {"mesh", 0}}});
  int rigid_node = -1;
  if (R > 0) {
    nodes.push_back({{"name", "rigid"}, {"mesh", 1}});
    rigid_node = 1;
  }
  const int cam_node0 = static_cast<int>(nodes.size());
  nodes.push_back(camera_node(a.cameras[0], 0));
  nodes.push_back(camera_node(a.cameras[1], 1));
  json scene_nodes = json::array();
  for (size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
  json cameras = json::array({camera_object(a.cameras[0]), camera_object(a.cameras[1])});
  json cams_ext = json::array({camera_ext(a.cameras[0], cam_node0), camera_ext(a.cameras[1], cam_node0 + 1)});
  cams_ext[0]["camera"] = 0;
  cams_ext[1]["camera"] = 1;

  const int ref_image = static_cast<int>(a.reference_prototype);              // view 0 prototype
  const int frame0_image = static_cast<int>(2 * N + 2);                        // view 0 reference frame
  json samplers = json::array({{{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", 33071}, {"wrapT", 33071}}});
  json textures = json::array({{{"sampler", 0}, {"source", ref_image}}});
  auto unlit_material = [](const char* name, int texture) {
    return json{{"name", name},
                {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", texture}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
                {"extensions", {{kUnlitExtension, json::object()}}}};
  };
  json materials = json::array({unlit_material("face", 0)});
  if (R > 0) {
    textures.push_back({{"sampler", 0}, {"source", frame0_image}});
    materials.push_back(unlit_material("rigid", 1));
  }

  const uint32_t minor = std::max(a.version_minor, content_minor_version(a));
  json ext = {{"version", std::to_string(a.version_major) + "." + std::to_string(minor)},
              {"subject", {{"name", a.subject.name}, {"language", a.subject.language},
                           {"landmarkMarkup", a.subject.landmark_markup}, {"generator", a.subject.generator}}},
              {"frameRate", static_cast<double>(a.frame_rate_hz)},
              {"mesh", 0}, {"node", 0},
              {"shape", shape_ext},
              {"cameras", cams_ext},
              {"views", views_ext},
              {"prototypes", protos_ext},
              {"phonemes", phon_ext}};
  if (R > 0) {
    ext["rigidMesh"] = 1;
    ext["rigidNode"] = rigid_node;
    ext["rigid"] = rigid_ext;
  }

  json root_ext = other_ext;
  root_ext[kExtensionName] = ext;
  json used = json::array();
  for (auto it = root_ext.begin(); it != root_ext.end(); ++it) used.push_back(it.key());
  used.push_back(kUnlitExtension);
  if (use_draco) used.push_back(kDracoExtension);
  std::vector<std::string> used_sorted = used.get<std::vector<std::string>>();
  std::sort(used_sorted.begin(), used_sorted.end());
  used_sorted.erase(std::unique(used_sorted.begin(), used_sorted.end()), used_sorted.end());

  b.bin.resize((b.bin.size() + 3) & ~size_t{3}, 0);
  if (b.bin.size() > kMaxGlbBytes) return Error::make(ErrorCode::kLimitExceeded, "asset larger than the 1 GiB GLB limit");
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "facet_format"}}},
              {"extensionsUsed", used_sorted},
              {"extensions", root_ext},
              {"scene", 0},
              {"scenes", json::array({{{"name", "facet"}, {"nodes", scene_nodes}}})},
              {"nodes", nodes},
              {"meshes", meshes},
              {"materials", materials},
              {"textures", textures},
              {"samplers", samplers},
              {"images", images},
              {"cameras", cameras},
              {"accessors", b.accessors},
              {"bufferViews", b.views},
              {"buffers", json::array({{{"byteLength", b.bin.size()}}})}};
  if (use_draco) doc["extensionsRequired"] = json::array({kDracoExtension});
  std::string text;
  try {
    text = doc.dump();
  } catch (const json::type_error& e) {  // a name, symbol or other string that is not UTF-8
    return Error::make(ErrorCode::kInvalidArgument, std::string("a string of the asset is not valid UTF-8 (") + e.what() + ")");
  }
  assemble_glb(text, b.bin, out);
  return {};
}

}  // namespace facet::format
