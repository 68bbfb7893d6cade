// Semantic validation of an Asset (see validate.h for the list of checks and issue codes).
#include "facet/format/validate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "facet/format/image_codec.h"

namespace facet::format {
namespace {

const std::string kExt = "/extensions/FACET_talking_head";
// Orthonormality tolerance of the modes (float storage of unit vectors of a few thousand values).
constexpr double kOrthoTolerance = 1e-4;

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

void check_finite(ValidationReport* r, const std::vector<float>& v, const std::string& ptr) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      r->add("FACET_NON_FINITE", Severity::kError, ptr, "value " + std::to_string(i) + " is NaN or infinite");
      return;
    }
  }
}

bool check_count(ValidationReport* r, size_t got, size_t want, const std::string& ptr, const std::string& what) {
  if (got == want) return true;
  r->add("FACET_COUNT_MISMATCH", Severity::kError, ptr, what + " holds " + std::to_string(got) + " values, expected " + std::to_string(want));
  return false;
}

// An error for the first of `values` that is not finite and > 0, named by label(index).
template <class Label>
void check_positive(ValidationReport* r, const std::vector<float>& values, const std::string& ptr, Label label) {
  for (size_t i = 0; i < values.size(); ++i)
    if (!(values[i] > 0) || !std::isfinite(values[i])) {
      r->add("FACET_VALUE_INVALID", Severity::kError, ptr, label(i) + " is " + num(values[i]) + "; it must be finite and > 0");
      return;
    }
}

void check_triangles(ValidationReport* r, const std::vector<uint32_t>& t, size_t bound, const std::string& ptr) {
  if (t.size() % 3 != 0) r->add("FACET_COUNT_MISMATCH", Severity::kError, ptr, "triangle index count is not a multiple of 3");
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= bound) {
      r->add("FACET_INDEX_OUT_OF_RANGE", Severity::kError, ptr,
             "index " + std::to_string(t[i]) + " at position " + std::to_string(i) + " >= vertex count " + std::to_string(bound));
      return;
    }
  }
  for (size_t i = 0; i + 2 < t.size(); i += 3) {
    if (t[i] == t[i + 1] || t[i + 1] == t[i + 2] || t[i] == t[i + 2]) {
      r->add("FACET_TRIANGLE_DEGENERATE", Severity::kWarning, ptr, "triangle " + std::to_string(i / 3) + " repeats a vertex");
      return;
    }
  }
}

// Landmark ids of a part's vertices (rule 24): -1 or a valid id, each at most once; the first
// finding is reported.
void check_landmark_ids(ValidationReport* r, const std::vector<int32_t>& ids, const std::string& markup,
                        const std::string& ptr, const std::string& vertex) {
  std::set<int32_t> seen;
  for (size_t i = 0; i < ids.size(); ++i) {
    const int32_t id = ids[i];
    if (id == -1) continue;
    if (id < -1 || (markup == "ibug68" && id > 67)) {
      r->add("FACET_LANDMARK_ID_INVALID", Severity::kError, ptr, vertex + " " + std::to_string(i) + " has landmark id " + std::to_string(id));
      return;
    }
    if (!seen.insert(id).second) {
      r->add("FACET_LANDMARK_ID_INVALID", Severity::kWarning, ptr, "landmark id " + std::to_string(id) + " appears twice");
      return;
    }
  }
}

void check_image(ValidationReport* r, const Image& im, uint32_t w, uint32_t h, const std::string& ptr, const std::string& what) {
  if (im.width_px != w || im.height_px != h) {
    r->add("FACET_IMAGE_SIZE_MISMATCH", Severity::kError, ptr,
           what + " is declared " + std::to_string(im.width_px) + "x" + std::to_string(im.height_px) + ", the layout needs " +
               std::to_string(w) + "x" + std::to_string(h));
    return;
  }
  std::vector<uint8_t> px;
  const Error e = decode_image(im, &px);
  if (e.code == ErrorCode::kImageSize) {
    r->add("FACET_IMAGE_SIZE_MISMATCH", Severity::kError, ptr, what + ": " + e.message);
  } else if (!e.ok()) {
    r->add("FACET_IMAGE_UNDECODABLE", Severity::kError, ptr, what + ": " + e.message);
  }
}

void check_camera(ValidationReport* r, const Camera& c, const std::string& ptr) {
  bool finite = std::isfinite(c.fx_px) && std::isfinite(c.fy_px) && std::isfinite(c.cx_px) && std::isfinite(c.cy_px);
  for (double d : c.R) finite = finite && std::isfinite(d);
  for (double d : c.t) finite = finite && std::isfinite(d);
  for (double d : c.distortion) finite = finite && std::isfinite(d);
  if (!finite) {
    r->add("FACET_NON_FINITE", Severity::kError, ptr, "camera holds NaN or infinity");
    return;
  }
  if (!(c.fx_px > 0) || !(c.fy_px > 0) || c.image_width_px == 0 || c.image_height_px == 0)
    r->add("FACET_CAMERA_INVALID", Severity::kError, ptr, "focal lengths and image size must be positive");
  // R must be a rotation: R R^T = I, det R = +1.
  double worst = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d += c.R[static_cast<size_t>(i * 3 + k)] * c.R[static_cast<size_t>(j * 3 + k)];
      worst = std::max(worst, std::fabs(d - (i == j ? 1.0 : 0.0)));
    }
  const auto& R = c.R;
  const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) + R[2] * (R[3] * R[7] - R[4] * R[6]);
  if (worst > 1e-6 || det < 0)
    r->add("FACET_CAMERA_INVALID", Severity::kError, ptr + "/rotation", "rotation is not a proper rotation matrix (|R R^T - I| = " + num(worst) + ", det " + num(det) + ")");
}

}  // namespace

const char* severity_name(Severity s) {
  switch (s) {
    case Severity::kError: return "Error";
    case Severity::kWarning: return "Warning";
    case Severity::kInfo: return "Information";
    case Severity::kHint: return "Hint";
  }
  return "Unknown";
}

int ValidationReport::num_errors() const {
  return static_cast<int>(std::count_if(messages.begin(), messages.end(), [](const ValidationMessage& m) { return m.severity == Severity::kError; }));
}
int ValidationReport::num_warnings() const {
  return static_cast<int>(std::count_if(messages.begin(), messages.end(), [](const ValidationMessage& m) { return m.severity == Severity::kWarning; }));
}
int ValidationReport::num_infos() const {
  return static_cast<int>(std::count_if(messages.begin(), messages.end(), [](const ValidationMessage& m) { return m.severity == Severity::kInfo; }));
}
int ValidationReport::num_hints() const {
  return static_cast<int>(std::count_if(messages.begin(), messages.end(), [](const ValidationMessage& m) { return m.severity == Severity::kHint; }));
}

void ValidationReport::add(std::string code, Severity severity, std::string pointer, std::string message) {
  messages.push_back({std::move(code), severity, std::move(pointer), std::move(message)});
}

std::string ValidationReport::to_json(const std::string& uri) const {
  nlohmann::ordered_json msgs = nlohmann::ordered_json::array();
  for (const auto& m : messages) {
    nlohmann::ordered_json j;
    j["code"] = m.code;
    j["message"] = m.message;
    j["severity"] = static_cast<int>(m.severity);
    j["pointer"] = m.pointer;
    msgs.push_back(std::move(j));
  }
  nlohmann::ordered_json root;
  if (!uri.empty()) root["uri"] = uri;
  root["validatorVersion"] = "facet-validate 1.0";
  root["issues"]["numErrors"] = num_errors();
  root["issues"]["numWarnings"] = num_warnings();
  root["issues"]["numInfos"] = num_infos();
  root["issues"]["numHints"] = num_hints();
  root["issues"]["messages"] = msgs;
  root["issues"]["truncated"] = false;
  // Messages quote strings of the asset; anything that is not UTF-8 is replaced, never thrown.
  return root.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

std::string ValidationReport::to_text() const {
  std::string s;
  for (const auto& m : messages)
    s += std::string(severity_name(m.severity)) + " " + m.code + (m.pointer.empty() ? "" : " at " + m.pointer) + ": " + m.message + "\n";
  s += std::to_string(num_errors()) + " errors, " + std::to_string(num_warnings()) + " warnings, " + std::to_string(num_infos()) +
       " infos, " + std::to_string(num_hints()) + " hints\n";
  return s;
}

ValidationReport report_from_read_error(const Error& error) {
  ValidationReport r;
  r.add(error_code_name(error.code), Severity::kError, error.pointer, error.message);
  return r;
}

void check_declared_version(const Asset& a, ValidationReport* r) {
  const uint32_t need = content_minor_version(a);
  if (a.version_major != kExtensionVersionMajor || a.version_minor >= need) return;
  const char* what = need == 4 ? "a texture by shape (phonemes.shapeTexture)"
                     : need == 3 ? "a dominance model (phonemes.dominanceTargets, dominanceWeights, dominanceTiming)"
                     : need == 2 ? "a background frame (views[].backgroundFrame)"
                                 : "phonemes.smoothnessWeights or phonemes.shapeCovariances";
  r->add("FACET_VERSION_BELOW_CONTENT", Severity::kWarning, kExt + "/version",
         "declares " + std::to_string(a.version_major) + "." + std::to_string(a.version_minor) + " but carries " + what +
             ", added in 1." + std::to_string(need) + ": a reader of the declared version may ignore it; declare 1." +
             std::to_string(need));
}

ValidationReport validate(const Asset& a) {
  ValidationReport r;
  if (a.version_major != kExtensionVersionMajor)
    r.add("FACET_VERSION_UNSUPPORTED", Severity::kError, kExt + "/version",
          "version " + std::to_string(a.version_major) + "." + std::to_string(a.version_minor) + " is not supported (this library: " +
              std::to_string(kExtensionVersionMajor) + ".x)");
  else if (a.version_minor > kExtensionVersionMinor)
    r.add("FACET_VERSION_UNSUPPORTED", Severity::kWarning, kExt + "/version", "newer minor version; unknown properties are ignored");

  const ShapeModel& s = a.shape;
  const size_t L = s.vertex_count, K = s.mode_count, N = a.prototype_count;
  const std::string sp = kExt + "/shape";
  if (L == 0) r.add("FACET_EMPTY", Severity::kError, sp + "/vertexCount", "the shape model has no vertices");
  if (K == 0) r.add("FACET_EMPTY", Severity::kWarning, sp + "/modeCount", "the shape model has no modes: the mouth cannot move");
  if (N == 0) r.add("FACET_EMPTY", Severity::kError, kExt + "/prototypes/count", "the asset has no prototypes");
  if (!(a.frame_rate_hz > 0) || !std::isfinite(a.frame_rate_hz))
    r.add("FACET_VALUE_INVALID", Severity::kError, kExt + "/frameRate", "frame rate must be positive, is " + num(a.frame_rate_hz));

  // Shape model.
  const bool mean_ok = check_count(&r, s.mean.size(), 3 * L, "/meshes/0/primitives/0/attributes/POSITION", "mean shape");
  const bool modes_ok = check_count(&r, s.modes.size(), K * 3 * L, sp + "/modes", "modes");
  const bool eig_ok = check_count(&r, s.eigenvalues.size(), K, sp + "/eigenvalues", "eigenvalues");
  check_count(&r, s.landmark_ids.size(), L, sp + "/landmarkIds", "landmark ids");
  check_finite(&r, s.mean, "/meshes/0/primitives/0/attributes/POSITION");
  check_finite(&r, s.modes, sp + "/modes");
  check_finite(&r, s.eigenvalues, sp + "/eigenvalues");
  check_triangles(&r, s.triangles, L, "/meshes/0/primitives/0/indices");
  if (s.triangles.empty()) r.add("FACET_EMPTY", Severity::kError, "/meshes/0/primitives/0/indices", "the face mesh has no triangles");
  if (eig_ok) {
    for (size_t k = 0; k < K; ++k) {
      if (!(s.eigenvalues[k] > 0)) {
        r.add("FACET_EIGENVALUE_NOT_POSITIVE", Severity::kError, sp + "/eigenvalues", "eigenvalue " + std::to_string(k) + " is " + num(s.eigenvalues[k]));
        break;
      }
    }
    for (size_t k = 1; k < K; ++k) {
      if (s.eigenvalues[k] > s.eigenvalues[k - 1]) {
        r.add("FACET_EIGENVALUES_NOT_SORTED", Severity::kError, sp + "/eigenvalues",
              "eigenvalue " + std::to_string(k) + " (" + num(s.eigenvalues[k]) + ") is larger than eigenvalue " + std::to_string(k - 1) + " (" + num(s.eigenvalues[k - 1]) + ")");
        break;
      }
    }
  }
  if (modes_ok && mean_ok && L > 0) {
    double worst = 0;
    size_t wi = 0, wj = 0;
    for (size_t i = 0; i < K; ++i) {
      for (size_t j = i; j < K; ++j) {
        double d = 0;
        const float* u = &s.modes[i * 3 * L];
        const float* v = &s.modes[j * 3 * L];
        for (size_t q = 0; q < 3 * L; ++q) d += static_cast<double>(u[q]) * v[q];
        const double dev = std::fabs(d - (i == j ? 1.0 : 0.0));
        if (dev > worst) worst = dev, wi = i, wj = j;
      }
    }
    if (worst > kOrthoTolerance || !std::isfinite(worst))
      r.add("FACET_MODES_NOT_ORTHONORMAL", Severity::kError, sp + "/modes",
            "u_" + std::to_string(wi) + " . u_" + std::to_string(wj) + " deviates by " + num(worst) + " from the identity (tolerance " + num(kOrthoTolerance) + ")");
  }
  check_landmark_ids(&r, s.landmark_ids, a.subject.landmark_markup, sp + "/landmarkIds", "vertex");

  // Rigid part.
  const RigidPart& rp = a.rigid;
  const size_t R = rp.positions.size() / 3;
  if (rp.positions.size() % 3 != 0) r.add("FACET_COUNT_MISMATCH", Severity::kError, "/meshes/1", "rigid positions are not a multiple of 3");
  if (R > 0) {
    check_count(&r, rp.uv0.size(), 2 * R, "/meshes/1/primitives/0/attributes/TEXCOORD_0", "rigid uv0");
    check_count(&r, rp.uv1.size(), 2 * R, "/meshes/1/primitives/0/attributes/TEXCOORD_1", "rigid uv1");
    check_count(&r, rp.landmark_ids.size(), R, kExt + "/rigid/landmarkIds", "rigid landmark ids");
    check_landmark_ids(&r, rp.landmark_ids, a.subject.landmark_markup, kExt + "/rigid/landmarkIds", "rigid vertex");
    check_triangles(&r, rp.triangles, R, "/meshes/1/primitives/0/indices");
    check_finite(&r, rp.positions, "/meshes/1/primitives/0/attributes/POSITION");
    check_finite(&r, rp.uv0, "/meshes/1/primitives/0/attributes/TEXCOORD_0");
    check_finite(&r, rp.uv1, "/meshes/1/primitives/0/attributes/TEXCOORD_1");
  }

  // Cameras and views.
  for (size_t vi = 0; vi < 2; ++vi) check_camera(&r, a.cameras[vi], kExt + "/cameras/" + std::to_string(vi));
  for (size_t vi = 0; vi < 2; ++vi) {
    const ViewLayout& v = a.views[vi];
    const std::string vp = kExt + "/views/" + std::to_string(vi);
    if (v.width_px == 0 || v.height_px == 0) {
      r.add("FACET_LAYOUT_INCOMPLETE", Severity::kError, vp + "/size", "layout size is zero");
      continue;
    }
    if (!(v.scale > 0) || !std::isfinite(v.scale) || !std::isfinite(v.origin_px[0]) || !std::isfinite(v.origin_px[1]))
      r.add("FACET_VALUE_INVALID", Severity::kError, vp + "/scale", "layout scale must be positive and origin finite");
    if (check_count(&r, v.vertices_px.size(), 2 * L, vp + "/vertices", "layout vertices")) {
      check_finite(&r, v.vertices_px, vp + "/vertices");
      for (size_t i = 0; i < L; ++i) {
        const float x = v.vertices_px[2 * i], y = v.vertices_px[2 * i + 1];
        if (x < 0 || y < 0 || x > static_cast<float>(v.width_px) || y > static_cast<float>(v.height_px)) {
          r.add("FACET_LAYOUT_OUT_OF_BOUNDS", Severity::kWarning, vp + "/vertices",
                "vertex " + std::to_string(i) + " at (" + num(x) + ", " + num(y) + ") lies outside the layout");
          break;
        }
      }
    }
    check_triangles(&r, v.triangles, L, vp + "/triangles");
    if (v.triangles.empty()) r.add("FACET_LAYOUT_INCOMPLETE", Severity::kError, vp + "/triangles", "no triangle is visible in this view");
    if (v.prototypes.size() != N) {
      r.add("FACET_LAYOUT_INCOMPLETE", Severity::kError, vp + "/prototypes",
            "view has " + std::to_string(v.prototypes.size()) + " prototype images, the asset has " + std::to_string(N) + " prototypes");
    }
    for (size_t p = 0; p < v.prototypes.size(); ++p)
      check_image(&r, v.prototypes[p], v.width_px, v.height_px, vp + "/prototypes/" + std::to_string(p), "prototype " + std::to_string(p));
    check_image(&r, v.mask, v.width_px, v.height_px, vp + "/mask", "mask");
    if (v.mask.channels != 1) r.add("FACET_LAYOUT_INCOMPLETE", Severity::kError, vp + "/mask/channels", "the mask must have 1 channel");
    const Camera& c = a.cameras[vi];
    check_image(&r, v.reference_frame, c.image_width_px, c.image_height_px, vp + "/referenceFrame", "reference frame");
    if (!v.background_frame.encoded.empty())
      check_image(&r, v.background_frame, c.image_width_px, c.image_height_px, vp + "/backgroundFrame", "background frame");
  }

  // Prototypes.
  const std::string pp = kExt + "/prototypes";
  if (N > 0 && a.reference_prototype >= N)
    r.add("FACET_INDEX_OUT_OF_RANGE", Severity::kError, pp + "/reference", "reference prototype " + std::to_string(a.reference_prototype) + " >= count " + std::to_string(N));
  check_count(&r, a.prototype_shape_coefficients.size(), N * K, pp + "/shapeCoefficients", "prototype shape coefficients");
  check_finite(&r, a.prototype_shape_coefficients, pp + "/shapeCoefficients");
  check_count(&r, a.prototype_frame_ids.size(), N, pp + "/frameIds", "prototype frame ids");

  // Phoneme model.
  const PhonemeModel& ph = a.phonemes;
  const std::string php = kExt + "/phonemes";
  const size_t C = ph.class_names.size(), D = ph.parameter_count;
  if (C == 0) r.add("FACET_PHONEME_TABLE_INCOMPLETE", Severity::kError, php + "/classes", "no phoneme classes");
  if (C > 0 && ph.silence_class >= C)
    r.add("FACET_INDEX_OUT_OF_RANGE", Severity::kError, php + "/silenceClass", "silence class " + std::to_string(ph.silence_class) + " >= class count");
  if (D != K + N)
    r.add("FACET_COUNT_MISMATCH", Severity::kError, php + "/parameterCount",
          "parameterCount is " + std::to_string(D) + ", modeCount + prototype count is " + std::to_string(K + N));
  std::set<std::string> names;
  for (size_t c = 0; c < C; ++c) {
    if (ph.class_names[c].empty() || !names.insert(ph.class_names[c]).second) {
      r.add("FACET_PHONEME_TABLE_INCOMPLETE", Severity::kError, php + "/classes/" + std::to_string(c), "class names must be non-empty and unique");
      break;
    }
  }
  std::vector<int> used(C, 0);
  std::set<std::string> symbols;
  for (size_t i = 0; i < ph.inventory.size(); ++i) {
    const auto& e = ph.inventory[i];
    const std::string ip = php + "/inventory/" + std::to_string(i);
    if (e.second >= C) {
      r.add("FACET_INDEX_OUT_OF_RANGE", Severity::kError, ip + "/class", "symbol '" + e.first + "' maps to class " + std::to_string(e.second) + " >= class count");
      continue;
    }
    used[e.second] = 1;
    if (e.first.empty() || !symbols.insert(e.first).second)
      r.add("FACET_PHONEME_TABLE_INCOMPLETE", Severity::kError, ip + "/symbol", "symbol '" + e.first + "' is empty or appears twice");
  }
  if (ph.inventory.empty()) r.add("FACET_PHONEME_TABLE_INCOMPLETE", Severity::kError, php + "/inventory", "the phoneme inventory is empty");
  for (size_t c = 0; c < C; ++c)
    if (!used[c] && c != ph.silence_class)
      r.add("FACET_PHONEME_TABLE_INCOMPLETE", Severity::kError, php + "/classes/" + std::to_string(c),
            "class '" + ph.class_names[c] + "' has no phoneme symbol mapped to it");
  const bool means_ok = check_count(&r, ph.means.size(), C * D, php + "/means", "class means");
  const bool vars_ok = check_count(&r, ph.variances.size(), C * D, php + "/variances", "class variances");
  check_finite(&r, ph.means, php + "/means");
  check_finite(&r, ph.variances, php + "/variances");
  if (vars_ok) {
    for (size_t i = 0; i < ph.variances.size(); ++i) {
      if (!(ph.variances[i] > 0)) {
        r.add("FACET_VARIANCE_NOT_POSITIVE", Severity::kError, php + "/variances",
              "class " + std::to_string(i / std::max<size_t>(D, 1)) + " dimension " + std::to_string(i % std::max<size_t>(D, 1)) + " has variance " + num(ph.variances[i]));
        break;
      }
    }
  }
  if (means_ok && D == K + N && N > 0) {
    for (size_t c = 0; c < C; ++c) {
      double sum = 0;
      for (size_t p = 0; p < N; ++p) sum += ph.means[c * D + K + p];
      if (std::fabs(sum - 1.0) > 1e-3) {
        r.add("FACET_TEXTURE_WEIGHTS_NOT_NORMALIZED", Severity::kWarning, php + "/means",
              "texture weights of class " + std::to_string(c) + " sum to " + num(sum) + ", not 1");
        break;
      }
    }
  }
  if (!(ph.smoothness >= 0) || !std::isfinite(ph.smoothness))
    r.add("FACET_VALUE_INVALID", Severity::kError, php + "/smoothness", "smoothness must be finite and >= 0");
  if (ph.smoothness_order != 1 && ph.smoothness_order != 2)
    r.add("FACET_VALUE_INVALID", Severity::kError, php + "/smoothnessOrder", "smoothness order must be 1 or 2");
  if (!ph.smoothness_weights.empty()) {
    if (check_count(&r, ph.smoothness_weights.size(), D, php + "/smoothnessWeights", "smoothness weights"))
      check_positive(&r, ph.smoothness_weights, php + "/smoothnessWeights",
                     [](size_t d) { return "smoothness weight of dimension " + std::to_string(d); });
  }
  if (!ph.shape_covariances.empty()) {
    const std::string cp = php + "/shapeCovariances";
    if (check_count(&r, ph.shape_covariances.size(), C * K * K, cp, "class shape covariances") && K > 0) {
      std::vector<double> L(K * K);
      for (size_t c = 0; c < C; ++c) {
        const float* S = ph.shape_covariances.data() + c * K * K;
        std::string problem;
        for (size_t i = 0; i < K && problem.empty(); ++i)
          for (size_t j = 0; j < K && problem.empty(); ++j) {
            const double a = S[i * K + j], b = S[j * K + i];
            if (!std::isfinite(a)) problem = "is not finite";
            else if (std::fabs(a - b) > 1e-5 * (std::fabs(a) + std::fabs(b)) + 1e-30) problem = "is not symmetric";
          }
        if (problem.empty() && vars_ok)
          for (size_t i = 0; i < K && problem.empty(); ++i) {
            const double v = ph.variances[c * D + i];
            if (std::fabs(S[i * K + i] - v) > 1e-3 * std::fabs(v)) problem = "has a diagonal that differs from the class variances";
          }
        // Positive definite: the Cholesky factorization succeeds.
        for (size_t i = 0; i < K && problem.empty(); ++i)
          for (size_t j = 0; j <= i && problem.empty(); ++j) {
            double s = S[i * K + j];
            for (size_t p = 0; p < j; ++p) s -= L[i * K + p] * L[j * K + p];
            if (i == j) {
              if (!(s > 0)) problem = "is not positive definite";
              else L[i * K + i] = std::sqrt(s);
            } else {
              L[i * K + j] = s / L[j * K + j];
            }
          }
        if (!problem.empty()) {
          r.add("FACET_VALUE_INVALID", Severity::kError, cp, "the shape covariance of class " + std::to_string(c) + " " + problem);
          break;
        }
      }
    }
  }
  if (!ph.dominance_targets.empty() || !ph.dominance_weights.empty() || !ph.dominance_timing.empty()) {
    const bool ok_t = check_count(&r, ph.dominance_targets.size(), C * D, php + "/dominanceTargets", "dominance targets");
    const bool ok_w = check_count(&r, ph.dominance_weights.size(), C * D, php + "/dominanceWeights", "dominance weights");
    const bool ok_g = check_count(&r, ph.dominance_timing.size(), C * 3, php + "/dominanceTiming", "dominance timing");
    if (ok_t)
      for (size_t i = 0; i < ph.dominance_targets.size(); ++i)
        if (!std::isfinite(ph.dominance_targets[i])) {
          r.add("FACET_VALUE_INVALID", Severity::kError, php + "/dominanceTargets",
                "the dominance target of class " + std::to_string(i / D) + ", dimension " + std::to_string(i % D) +
                    " is not finite");
          break;
        }
    if (ok_w)
      check_positive(&r, ph.dominance_weights, php + "/dominanceWeights", [D](size_t i) {
        return "the dominance weight of class " + std::to_string(i / D) + ", dimension " + std::to_string(i % D);
      });
    if (ok_g)
      for (size_t c = 0; c < C; ++c) {
        const float* g = ph.dominance_timing.data() + 3 * c;
        if (!(g[0] >= 0 && g[0] <= 0.5f) || !(g[1] > 0) || !(g[2] > 0) || !std::isfinite(g[1]) || !std::isfinite(g[2])) {
          r.add("FACET_VALUE_INVALID", Severity::kError, php + "/dominanceTiming",
                "the dominance timing of class " + std::to_string(c) + " is (" + num(g[0]) + ", " + num(g[1]) + ", " +
                    num(g[2]) + "); the plateau fraction must be in [0, 0.5] and both rates finite and > 0");
          break;
        }
      }
  }
  if (!ph.shape_texture_table.empty() || !ph.shape_texture_scale.empty() || ph.shape_texture_neighbours != 0) {
    const std::string sp = php + "/shapeTexture";
    const size_t K = a.shape.mode_count;
    if (K == 0 || D <= K || ph.shape_texture_table.empty() || ph.shape_texture_table.size() % D != 0) {
      r.add("FACET_COUNT_MISMATCH", Severity::kError, sp + "/table",
            "the texture by shape holds " + std::to_string(ph.shape_texture_table.size()) +
                " values; it needs shape modes, prototypes and whole rows of " + std::to_string(D));
    } else {
      const size_t R = ph.shape_texture_table.size() / D;
      check_count(&r, ph.shape_texture_scale.size(), K, sp + "/scale", "texture-by-shape scales");
      for (size_t i = 0; i < ph.shape_texture_table.size(); ++i)
        if (!std::isfinite(ph.shape_texture_table[i])) {
          r.add("FACET_VALUE_INVALID", Severity::kError, sp + "/table",
                "row " + std::to_string(i / D) + ", dimension " + std::to_string(i % D) + " is not finite");
          break;
        }
      check_positive(&r, ph.shape_texture_scale, sp + "/scale",
                     [](size_t k) { return "the scale of shape mode " + std::to_string(k); });
      if (ph.shape_texture_neighbours < 1 || ph.shape_texture_neighbours > R)
        r.add("FACET_VALUE_INVALID", Severity::kError, sp + "/neighbours",
              "neighbours is " + std::to_string(ph.shape_texture_neighbours) + "; it must lie in [1, " + std::to_string(R) + "]");
      if (!(ph.shape_texture_blend >= 0 && ph.shape_texture_blend <= 1))
        r.add("FACET_VALUE_INVALID", Severity::kError, sp + "/blend",
              "blend is " + num(ph.shape_texture_blend) + "; it must lie in [0, 1]");
      // The rows' texture weights are training frames' blends: on the simplex up to the fit's tolerance.
      for (size_t i = 0; i < R; ++i) {
        double sum = 0;
        for (size_t j = K; j < D; ++j) sum += ph.shape_texture_table[i * D + j];
        if (std::isfinite(sum) && std::fabs(sum - 1.0) > 1e-3) {
          r.add("FACET_TEXTURE_WEIGHTS_NOT_NORMALIZED", Severity::kWarning, sp + "/table",
                "the texture weights of row " + std::to_string(i) + " sum to " + num(static_cast<float>(sum)) +
                    ", not 1; the planned texture will not be a blend");
          break;
        }
      }
    }
  }
  return r;
}

}  // namespace facet::format
