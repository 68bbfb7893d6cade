// validate(): each issue code is raised by the damage it names, with its pointer; the report's
// JSON has the glTF-Validator shape.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "facet/format/gltf_io.h"
#include "facet/format/synthetic_asset.h"
#include "facet/format/validate.h"

namespace facet::format {
namespace {

const std::string kExt = "/extensions/FACET_talking_head";

const ValidationMessage* find(const ValidationReport& r, const std::string& code) {
  for (const auto& m : r.messages)
    if (m.code == code) return &m;
  return nullptr;
}

void expect_issue(const Asset& a, const std::string& code, const std::string& pointer, Severity sev = Severity::kError) {
  const ValidationReport r = validate(a);
  const ValidationMessage* m = find(r, code);
  ASSERT_NE(m, nullptr) << "expected " << code << ", got:\n" << r.to_text();
  EXPECT_EQ(m->pointer, pointer);
  EXPECT_EQ(m->severity, sev);
  EXPECT_FALSE(m->message.empty());
}

Asset good() { return make_synthetic_asset({}); }

TEST(Validate, SyntheticAssetHasNoIssues) {
  const ValidationReport r = validate(good());
  EXPECT_TRUE(r.valid());
  EXPECT_TRUE(r.messages.empty()) << r.to_text();
}

TEST(Validate, Version) {
  Asset a = good();
  a.version_major = 2;
  expect_issue(a, "FACET_VERSION_UNSUPPORTED", kExt + "/version");
}

// A reader of the declared version may ignore what a later minor version added.
TEST(Validate, VersionBelowContent) {
  Asset a = good();
  a.version_minor = 0;
  a.phonemes.dominance_targets = a.phonemes.means;
  a.phonemes.dominance_weights.assign(a.phonemes.means.size(), 1.0f);
  a.phonemes.dominance_timing.assign(3 * a.phonemes.class_names.size(), 0.25f);
  EXPECT_EQ(content_minor_version(a), 3u);
  EXPECT_TRUE(validate(a).messages.empty()) << validate(a).to_text();   // in memory: the writer raises it
  ValidationReport r;
  check_declared_version(a, &r);
  ASSERT_EQ(r.messages.size(), 1u) << r.to_text();
  EXPECT_EQ(r.messages[0].code, "FACET_VERSION_BELOW_CONTENT");
  EXPECT_EQ(r.messages[0].severity, Severity::kWarning);
  EXPECT_EQ(r.messages[0].pointer, kExt + "/version");
  EXPECT_NE(r.to_text().find("declare 1.3"), std::string::npos) << r.to_text();
  EXPECT_TRUE(r.valid());
  a.version_minor = 3;
  ValidationReport ok;
  check_declared_version(a, &ok);
  EXPECT_TRUE(ok.messages.empty()) << ok.to_text();
  // What the writer declares always holds the content.
  std::vector<uint8_t> glb;
  a.version_minor = 0;
  ASSERT_TRUE(write_glb(a, &glb).ok());
  Asset back;
  ASSERT_TRUE(read_glb(glb.data(), glb.size(), &back).ok());
  EXPECT_EQ(back.version_minor, 3u);
  ValidationReport none;
  check_declared_version(back, &none);
  EXPECT_TRUE(none.messages.empty()) << none.to_text();
}

TEST(Validate, CountsConsistent) {
  Asset a = good();
  a.shape.eigenvalues.pop_back();
  expect_issue(a, "FACET_COUNT_MISMATCH", kExt + "/shape/eigenvalues");
  a = good();
  a.phonemes.parameter_count += 1;
  expect_issue(a, "FACET_COUNT_MISMATCH", kExt + "/phonemes/parameterCount");
  a = good();
  a.prototype_frame_ids.push_back(3);
  expect_issue(a, "FACET_COUNT_MISMATCH", kExt + "/prototypes/frameIds");
}

TEST(Validate, IndicesInRange) {
  Asset a = good();
  a.shape.triangles[5] = a.shape.vertex_count + 3;
  expect_issue(a, "FACET_INDEX_OUT_OF_RANGE", "/meshes/0/primitives/0/indices");
  a = good();
  a.views[1].triangles[0] = 9999;
  expect_issue(a, "FACET_INDEX_OUT_OF_RANGE", kExt + "/views/1/triangles");
  a = good();
  a.reference_prototype = a.prototype_count;
  expect_issue(a, "FACET_INDEX_OUT_OF_RANGE", kExt + "/prototypes/reference");
  a = good();
  a.phonemes.inventory[2].second = 99;
  expect_issue(a, "FACET_INDEX_OUT_OF_RANGE", kExt + "/phonemes/inventory/2/class");
}

TEST(Validate, ModesOrthonormal) {
  Asset a = good();
  for (size_t j = 0; j < 3 * a.shape.vertex_count; ++j) a.shape.modes[3 * a.shape.vertex_count + j] += 0.01f * a.shape.modes[j];
  expect_issue(a, "FACET_MODES_NOT_ORTHONORMAL", kExt + "/shape/modes");
  a = good();
  for (size_t j = 0; j < 3 * a.shape.vertex_count; ++j) a.shape.modes[j] *= 1.01f;  // no longer unit length
  expect_issue(a, "FACET_MODES_NOT_ORTHONORMAL", kExt + "/shape/modes");
}

TEST(Validate, EigenvaluesPositiveAndSorted) {
  Asset a = good();
  a.shape.eigenvalues[2] = -1e-6f;
  expect_issue(a, "FACET_EIGENVALUE_NOT_POSITIVE", kExt + "/shape/eigenvalues");
  a = good();
  std::swap(a.shape.eigenvalues[0], a.shape.eigenvalues[1]);
  expect_issue(a, "FACET_EIGENVALUES_NOT_SORTED", kExt + "/shape/eigenvalues");
}

TEST(Validate, LayoutComplete) {
  Asset a = good();
  a.views[1].prototypes.pop_back();
  expect_issue(a, "FACET_LAYOUT_INCOMPLETE", kExt + "/views/1/prototypes");
  a = good();
  a.views[0].triangles.clear();
  expect_issue(a, "FACET_LAYOUT_INCOMPLETE", kExt + "/views/0/triangles");
  a = good();
  a.views[0].vertices_px[0] = -50;
  expect_issue(a, "FACET_LAYOUT_OUT_OF_BOUNDS", kExt + "/views/0/vertices", Severity::kWarning);
}

TEST(Validate, VariancesPositive) {
  Asset a = good();
  a.phonemes.variances[7] = 0;
  expect_issue(a, "FACET_VARIANCE_NOT_POSITIVE", kExt + "/phonemes/variances");
}

TEST(Validate, PhonemeTableComplete) {
  Asset a = good();
  // Remove every symbol of class 3 ("uw").
  auto& inv = a.phonemes.inventory;
  inv.erase(std::remove_if(inv.begin(), inv.end(), [](const auto& e) { return e.second == 3; }), inv.end());
  expect_issue(a, "FACET_PHONEME_TABLE_INCOMPLETE", kExt + "/phonemes/classes/3");
  a = good();
  a.phonemes.inventory.push_back(a.phonemes.inventory[0]);
  expect_issue(a, "FACET_PHONEME_TABLE_INCOMPLETE", kExt + "/phonemes/inventory/" + std::to_string(a.phonemes.inventory.size() - 1) + "/symbol");
}

TEST(Validate, ImagesDecodableAndOfDeclaredSize) {
  Asset a = good();
  a.views[0].prototypes[2].encoded.resize(60);
  expect_issue(a, "FACET_IMAGE_UNDECODABLE", kExt + "/views/0/prototypes/2");
  a = good();
  a.views[1].mask = a.views[1].reference_frame;  // 160x120 where 64x48 is needed
  expect_issue(a, "FACET_IMAGE_SIZE_MISMATCH", kExt + "/views/1/mask");
  a = good();
  a.views[1].reference_frame.height_px = 121;
  expect_issue(a, "FACET_IMAGE_SIZE_MISMATCH", kExt + "/views/1/referenceFrame");
  // An optional background frame is checked like the reference frame.
  a = good();
  a.views[0].background_frame = a.views[0].mask;   // 64x48 where the camera's 160x120 is needed
  expect_issue(a, "FACET_IMAGE_SIZE_MISMATCH", kExt + "/views/0/backgroundFrame");
  a = good();
  a.views[1].background_frame = a.views[1].reference_frame;
  a.views[1].background_frame.encoded.resize(50);
  expect_issue(a, "FACET_IMAGE_UNDECODABLE", kExt + "/views/1/backgroundFrame");
}

TEST(Validate, FiniteNumbers) {
  Asset a = good();
  a.phonemes.means[3] = std::numeric_limits<float>::infinity();
  expect_issue(a, "FACET_NON_FINITE", kExt + "/phonemes/means");
  a = good();
  a.cameras[1].t[0] = std::nan("");
  expect_issue(a, "FACET_NON_FINITE", kExt + "/cameras/1");
}

TEST(Validate, CameraIsARotation) {
  Asset a = good();
  a.cameras[0].R[0] = 2.0;
  expect_issue(a, "FACET_CAMERA_INVALID", kExt + "/cameras/0/rotation");
}

TEST(Validate, SmoothnessWeights) {
  Asset a = good();
  a.phonemes.smoothness_weights.assign(a.phonemes.parameter_count, 2.0f);
  EXPECT_EQ(validate(a).num_errors(), 0) << validate(a).to_text();
  a.phonemes.smoothness_weights.pop_back();
  expect_issue(a, "FACET_COUNT_MISMATCH", kExt + "/phonemes/smoothnessWeights");
  a = good();
  a.phonemes.smoothness_weights.assign(a.phonemes.parameter_count, 2.0f);
  a.phonemes.smoothness_weights[3] = 0.0f;
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/smoothnessWeights");
}

TEST(Validate, ShapeCovariances) {
  const Asset g = good();
  const size_t C = g.phonemes.class_names.size(), K = g.shape.mode_count, D = g.phonemes.parameter_count;
  auto with_covariances = [&](float off) {
    Asset a = g;
    a.phonemes.shape_covariances.assign(C * K * K, 0.0f);
    for (size_t c = 0; c < C; ++c)
      for (size_t i = 0; i < K; ++i)
        for (size_t j = 0; j < K; ++j) {
          const float vi = a.phonemes.variances[c * D + i], vj = a.phonemes.variances[c * D + j];
          a.phonemes.shape_covariances[(c * K + i) * K + j] = i == j ? vi : off * std::sqrt(vi * vj);
        }
    return a;
  };
  Asset a = with_covariances(0.3f);
  EXPECT_EQ(validate(a).num_errors(), 0) << validate(a).to_text();
  a.phonemes.shape_covariances.pop_back();
  expect_issue(a, "FACET_COUNT_MISMATCH", kExt + "/phonemes/shapeCovariances");
  a = with_covariances(0.3f);
  a.phonemes.shape_covariances[1] *= 2.0f;   // (0, 1) no longer equals (1, 0)
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/shapeCovariances");
  a = with_covariances(1.5f);                // correlation > 1: not positive definite
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/shapeCovariances");
  a = with_covariances(0.3f);
  a.phonemes.shape_covariances[0] *= 1.5f;   // diagonal differs from the class variance
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/shapeCovariances");
}

TEST(Validate, DominanceModel) {
  SyntheticAssetOptions o;
  o.dominance_model = true;
  const Asset g = make_synthetic_asset(o);
  EXPECT_EQ(validate(g).num_errors(), 0) << validate(g).to_text();
  Asset a = g;
  a.phonemes.dominance_weights.pop_back();
  expect_issue(a, "FACET_COUNT_MISMATCH", kExt + "/phonemes/dominanceWeights");
  a = g;
  a.phonemes.dominance_timing.push_back(1.0f);
  expect_issue(a, "FACET_COUNT_MISMATCH", kExt + "/phonemes/dominanceTiming");
  a = g;
  a.phonemes.dominance_weights[5] = -1.0f;
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/dominanceWeights");
  a = g;
  a.phonemes.dominance_targets[2] = NAN;
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/dominanceTargets");
  a = g;
  a.phonemes.dominance_timing[3] = 0.6f;   // class 1's plateau fraction
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/dominanceTiming");
  a = g;
  a.phonemes.dominance_timing[4] = 0.0f;   // class 1's rate before
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/dominanceTiming");
}

TEST(Validate, ShapeTexture) {
  SyntheticAssetOptions o;
  o.shape_texture = true;
  const Asset g = make_synthetic_asset(o);
  ASSERT_FALSE(g.phonemes.shape_texture_table.empty());
  EXPECT_EQ(validate(g).num_errors(), 0) << validate(g).to_text();
  EXPECT_EQ(validate(g).num_warnings(), 0) << validate(g).to_text();
  const std::string sp = kExt + "/phonemes/shapeTexture";
  Asset a = g;
  a.phonemes.shape_texture_table.pop_back();   // not whole rows
  expect_issue(a, "FACET_COUNT_MISMATCH", sp + "/table");
  a = g;
  a.phonemes.shape_texture_scale.push_back(1.0f);
  expect_issue(a, "FACET_COUNT_MISMATCH", sp + "/scale");
  a = g;
  a.phonemes.shape_texture_scale[0] = 0.0f;
  expect_issue(a, "FACET_VALUE_INVALID", sp + "/scale");
  a = g;
  a.phonemes.shape_texture_table[1] = NAN;
  expect_issue(a, "FACET_VALUE_INVALID", sp + "/table");
  a = g;
  a.phonemes.shape_texture_neighbours = static_cast<uint32_t>(a.phonemes.shape_texture_table.size() / a.phonemes.parameter_count) + 1;
  expect_issue(a, "FACET_VALUE_INVALID", sp + "/neighbours");
  a = g;
  a.phonemes.shape_texture_blend = 1.5f;
  expect_issue(a, "FACET_VALUE_INVALID", sp + "/blend");
  a = g;
  a.phonemes.shape_texture_table[a.shape.mode_count] = 0.5f;   // row 0's texture weights sum to 0.5
  expect_issue(a, "FACET_TEXTURE_WEIGHTS_NOT_NORMALIZED", sp + "/table", Severity::kWarning);
}

TEST(Validate, OtherValues) {
  Asset a = good();
  a.phonemes.smoothness_order = 3;
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/phonemes/smoothnessOrder");
  a = good();
  a.frame_rate_hz = 0;
  expect_issue(a, "FACET_VALUE_INVALID", kExt + "/frameRate");
  a = good();
  a.phonemes.means[a.shape.mode_count] += 0.5f;
  expect_issue(a, "FACET_TEXTURE_WEIGHTS_NOT_NORMALIZED", kExt + "/phonemes/means", Severity::kWarning);
  a = good();
  a.shape.landmark_ids[0] = 200;
  expect_issue(a, "FACET_LANDMARK_ID_INVALID", kExt + "/shape/landmarkIds");
  a = good();
  ASSERT_GE(a.rigid.landmark_ids.size(), 2u);
  a.rigid.landmark_ids[0] = 99;   // the rigid part's ids are held to the same rule
  expect_issue(a, "FACET_LANDMARK_ID_INVALID", kExt + "/rigid/landmarkIds");
  a = good();
  a.rigid.landmark_ids[0] = -5;
  expect_issue(a, "FACET_LANDMARK_ID_INVALID", kExt + "/rigid/landmarkIds");
  a = good();
  a.rigid.landmark_ids[1] = 30;
  a.rigid.landmark_ids[0] = 30;
  expect_issue(a, "FACET_LANDMARK_ID_INVALID", kExt + "/rigid/landmarkIds", Severity::kWarning);
  a = good();
  a.shape.triangles[1] = a.shape.triangles[0];
  expect_issue(a, "FACET_TRIANGLE_DEGENERATE", "/meshes/0/primitives/0/indices", Severity::kWarning);
}

TEST(Validate, JsonReportHasTheGltfValidatorShape) {
  Asset a = good();
  a.shape.eigenvalues[2] = -1;
  a.views[0].vertices_px[0] = -50;
  const ValidationReport r = validate(a);
  const auto j = nlohmann::json::parse(r.to_json("x.glb"));
  EXPECT_EQ(j["uri"], "x.glb");
  EXPECT_EQ(j["issues"]["numErrors"].get<int>(), r.num_errors());
  EXPECT_EQ(j["issues"]["numWarnings"].get<int>(), 1);
  EXPECT_EQ(j["issues"]["numInfos"].get<int>(), 0);
  EXPECT_EQ(j["issues"]["numHints"].get<int>(), 0);
  ASSERT_EQ(j["issues"]["messages"].size(), r.messages.size());
  const auto& m = j["issues"]["messages"][0];
  EXPECT_TRUE(m["code"].is_string());
  EXPECT_TRUE(m["severity"].is_number_integer());
  EXPECT_TRUE(m["pointer"].is_string());
  EXPECT_TRUE(m["message"].is_string());
  EXPECT_NE(r.to_text().find("FACET_EIGENVALUE_NOT_POSITIVE"), std::string::npos);
}

TEST(Validate, ReadErrorsBecomeOneErrorMessage) {
  const ValidationReport r = report_from_read_error(Error::make(ErrorCode::kTruncated, "ends early", "glb:8"));
  ASSERT_EQ(r.messages.size(), 1u);
  EXPECT_EQ(r.messages[0].code, "TRUNCATED");
  EXPECT_EQ(r.messages[0].pointer, "glb:8");
  EXPECT_FALSE(r.valid());
}

}  // namespace
}  // namespace facet::format
