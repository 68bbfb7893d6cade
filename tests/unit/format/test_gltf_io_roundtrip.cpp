// write_glb -> read_glb gives back the same Asset (floats bit-exact), with and without Draco,
// and the written glTF has the layout the FACET_talking_head spec prescribes.
#include <gtest/gtest.h>

#include <cmath>

#include "facet/format/gltf_io.h"
#include "facet/format/synthetic_asset.h"
#include "facet/format/validate.h"
#include "format_test_support.h"

namespace facet::format {
namespace {

using testing::GlbParts;

Asset round_trip(const Asset& a, std::vector<uint8_t>* glb_out = nullptr) {
  std::vector<uint8_t> glb;
  Error e = write_glb(a, &glb);
  EXPECT_TRUE(e.ok()) << e.to_string();
  Asset b;
  e = read_glb(glb.data(), glb.size(), &b);
  EXPECT_TRUE(e.ok()) << e.to_string();
  if (glb_out) *glb_out = glb;
  return b;
}

// The synthetic asset made with `o`, written and read back: both assets and the glb's parts.
struct SyntheticRoundTrip {
  Asset a, b;
  GlbParts parts;
};
SyntheticRoundTrip round_trip_synthetic(const SyntheticAssetOptions& o) {
  SyntheticRoundTrip t;
  t.a = make_synthetic_asset(o);
  std::vector<uint8_t> glb;
  t.b = round_trip(t.a, &glb);
  t.parts = GlbParts::split(glb);
  return t;
}

TEST(GltfIoRoundTrip, DefaultSyntheticAssetIsExact) {
  const Asset a = make_synthetic_asset({});
  const Asset b = round_trip(a);
  testing::expect_same_asset(a, b);
  EXPECT_EQ(validate(b).num_errors(), 0);
}

// phonemes.smoothnessWeights (1.1): round-trips bit-exactly, and the writer declares 1.1 for an
// asset that has them and 1.0 for one that has not.
TEST(GltfIoRoundTrip, SmoothnessWeightsAndTheVersionTheyNeed) {
  Asset a = make_synthetic_asset({});
  const std::vector<uint8_t> plain = [&] {
    std::vector<uint8_t> glb;
    EXPECT_TRUE(write_glb(a, &glb).ok());
    return glb;
  }();
  EXPECT_EQ(GlbParts::split(plain).json["extensions"]["FACET_talking_head"]["version"], "1.0");
  a.phonemes.smoothness_weights.resize(a.phonemes.parameter_count);
  for (size_t d = 0; d < a.phonemes.smoothness_weights.size(); ++d)
    a.phonemes.smoothness_weights[d] = 0.5f + 0.25f * static_cast<float>(d);
  std::vector<uint8_t> glb;
  const Asset b = round_trip(a, &glb);
  const GlbParts parts = GlbParts::split(glb);
  EXPECT_EQ(parts.json["extensions"]["FACET_talking_head"]["version"], "1.1");
  EXPECT_TRUE(parts.json["extensions"]["FACET_talking_head"]["phonemes"].contains("smoothnessWeights"));
  EXPECT_TRUE(testing::same_floats(a.phonemes.smoothness_weights, b.phonemes.smoothness_weights));
  EXPECT_EQ(b.version_minor, 1u);
  a.version_minor = 1;
  testing::expect_same_asset(a, b);
  const ValidationReport r = validate(b);
  EXPECT_EQ(r.num_errors(), 0) << r.to_text();
  EXPECT_EQ(r.num_warnings(), 0) << r.to_text();
  // Shape covariances alone also need 1.1, and round-trip bit-exactly.
  Asset c = make_synthetic_asset({});
  const size_t C = c.phonemes.class_names.size(), K = c.shape.mode_count, D = c.phonemes.parameter_count;
  c.phonemes.shape_covariances.assign(C * K * K, 0.0f);
  for (size_t k = 0; k < C; ++k)
    for (size_t i = 0; i < K; ++i) c.phonemes.shape_covariances[(k * K + i) * K + i] = c.phonemes.variances[k * D + i];
  std::vector<uint8_t> glb_c;
  const Asset d = round_trip(c, &glb_c);
  EXPECT_EQ(GlbParts::split(glb_c).json["extensions"]["FACET_talking_head"]["version"], "1.1");
  EXPECT_TRUE(testing::same_floats(c.phonemes.shape_covariances, d.phonemes.shape_covariances));
  EXPECT_EQ(validate(d).num_errors(), 0) << validate(d).to_text();
}

// views[i].backgroundFrame (1.2): round-trips, and only an asset that has one declares 1.2.
TEST(GltfIoRoundTrip, BackgroundFramesAndTheVersionTheyNeed) {
  SyntheticAssetOptions o;
  o.background_frames = true;
  const Asset a = make_synthetic_asset(o);
  ASSERT_FALSE(a.views[1].background_frame.encoded.empty());
  std::vector<uint8_t> glb;
  const Asset b = round_trip(a, &glb);
  const GlbParts parts = GlbParts::split(glb);
  const auto& ext = parts.json["extensions"]["FACET_talking_head"];
  EXPECT_EQ(ext["version"], "1.2");
  EXPECT_TRUE(ext["views"][0].contains("backgroundFrame"));
  ASSERT_TRUE(ext["views"][1].contains("backgroundFrame"));
  ASSERT_TRUE(ext["views"][1]["backgroundFrame"].contains("image"));
  EXPECT_NE(ext["views"][1]["backgroundFrame"]["image"], ext["views"][1]["referenceFrame"]["image"]);
  Asset expected = a;
  expected.version_minor = 2;
  testing::expect_same_asset(expected, b);
  const ValidationReport r = validate(b);
  EXPECT_EQ(r.num_errors(), 0) << r.to_text();
  EXPECT_EQ(r.num_warnings(), 0) << r.to_text();
  // Without them: no member, and the version the rest needs.
  std::vector<uint8_t> plain;
  ASSERT_TRUE(write_glb(make_synthetic_asset({}), &plain).ok());
  const GlbParts pp = GlbParts::split(plain);
  EXPECT_FALSE(pp.json["extensions"]["FACET_talking_head"]["views"][0].contains("backgroundFrame"));
  EXPECT_EQ(pp.json["extensions"]["FACET_talking_head"]["version"], "1.0");
}

// phonemes.dominance* (1.3): round-trip bit-exactly, declare 1.3, and a glb with only some of the
// three accessors is refused naming the missing one.
TEST(GltfIoRoundTrip, DominanceModelAndTheVersionItNeeds) {
  SyntheticAssetOptions o;
  o.dominance_model = true;
  const auto [a, b, parts] = round_trip_synthetic(o);
  ASSERT_FALSE(a.phonemes.dominance_targets.empty());
  const auto& ph = parts.json["extensions"]["FACET_talking_head"]["phonemes"];
  EXPECT_EQ(parts.json["extensions"]["FACET_talking_head"]["version"], "1.3");
  for (const char* k : {"dominanceTargets", "dominanceWeights", "dominanceTiming"}) EXPECT_TRUE(ph.contains(k)) << k;
  EXPECT_TRUE(testing::same_floats(a.phonemes.dominance_targets, b.phonemes.dominance_targets));
  EXPECT_TRUE(testing::same_floats(a.phonemes.dominance_weights, b.phonemes.dominance_weights));
  EXPECT_TRUE(testing::same_floats(a.phonemes.dominance_timing, b.phonemes.dominance_timing));
  EXPECT_EQ(b.version_minor, 3u);
  const ValidationReport r = validate(b);
  EXPECT_EQ(r.num_errors(), 0) << r.to_text();
  EXPECT_EQ(r.num_warnings(), 0) << r.to_text();
  for (const char* k : {"dominanceTargets", "dominanceWeights", "dominanceTiming"}) {
    GlbParts p = parts;
    p.json["extensions"]["FACET_talking_head"]["phonemes"].erase(k);
    const std::vector<uint8_t> bad = p.join();
    Asset out;
    const Error e = read_glb(bad.data(), bad.size(), &out);
    EXPECT_EQ(e.code, ErrorCode::kMissingProperty) << k << ": " << e.to_string();
    EXPECT_NE(e.message.find(std::string("'") + k + "'"), std::string::npos) << e.to_string();
    EXPECT_EQ(e.pointer, "/extensions/FACET_talking_head/phonemes") << e.to_string();
  }
  // Wrong counts are refused by the writer.
  Asset c = a;
  c.phonemes.dominance_timing.pop_back();
  std::vector<uint8_t> none;
  EXPECT_EQ(write_glb(c, &none).code, ErrorCode::kCountMismatch);
}

// phonemes.shapeTexture (1.4): round-trips bit-exactly, declares 1.4; a reader refuses a missing
// member, neighbours beyond the rows and a blend outside [0, 1]; the writer refuses partial rows.
TEST(GltfIoRoundTrip, ShapeTextureAndTheVersionItNeeds) {
  SyntheticAssetOptions o;
  o.shape_texture = true;
  o.dominance_model = true;
  const auto [a, b, parts] = round_trip_synthetic(o);
  ASSERT_FALSE(a.phonemes.shape_texture_table.empty());
  const auto& st = parts.json["extensions"]["FACET_talking_head"]["phonemes"]["shapeTexture"];
  EXPECT_EQ(parts.json["extensions"]["FACET_talking_head"]["version"], "1.4");
  EXPECT_EQ(st["rows"], a.prototype_frame_ids.size());
  EXPECT_EQ(st["neighbours"], 2);
  EXPECT_TRUE(testing::same_floats(a.phonemes.shape_texture_table, b.phonemes.shape_texture_table));
  EXPECT_TRUE(testing::same_floats(a.phonemes.shape_texture_scale, b.phonemes.shape_texture_scale));
  EXPECT_EQ(b.phonemes.shape_texture_neighbours, 2u);
  EXPECT_EQ(b.phonemes.shape_texture_blend, 0.5f);
  EXPECT_EQ(b.version_minor, 4u);
  const ValidationReport r = validate(b);
  EXPECT_EQ(r.num_errors(), 0) << r.to_text();
  const std::string sp = "/extensions/FACET_talking_head/phonemes/shapeTexture";
  for (const char* k : {"rows", "table", "scale", "neighbours", "blend"}) {
    GlbParts p = parts;
    p.json["extensions"]["FACET_talking_head"]["phonemes"]["shapeTexture"].erase(k);
    const std::vector<uint8_t> bad = p.join();
    Asset out;
    const Error e = read_glb(bad.data(), bad.size(), &out);
    EXPECT_EQ(e.code, ErrorCode::kMissingProperty) << k << ": " << e.to_string();
    EXPECT_EQ(e.pointer, sp) << k << ": " << e.to_string();
  }
  {
    GlbParts p = parts;
    p.json["extensions"]["FACET_talking_head"]["phonemes"]["shapeTexture"]["neighbours"] = st["rows"].get<int>() + 1;
    const std::vector<uint8_t> bad = p.join();
    Asset out;
    EXPECT_EQ(read_glb(bad.data(), bad.size(), &out).code, ErrorCode::kInvalidValue);
  }
  {
    GlbParts p = parts;
    p.json["extensions"]["FACET_talking_head"]["phonemes"]["shapeTexture"]["blend"] = -0.25;
    const std::vector<uint8_t> bad = p.join();
    Asset out;
    const Error e = read_glb(bad.data(), bad.size(), &out);
    EXPECT_EQ(e.code, ErrorCode::kInvalidValue);
    EXPECT_EQ(e.pointer, sp + "/blend");
  }
  Asset c = a;
  c.phonemes.shape_texture_table.pop_back();
  std::vector<uint8_t> none;
  EXPECT_EQ(write_glb(c, &none).code, ErrorCode::kCountMismatch);
  c = a;
  c.phonemes.shape_texture_blend = 2.0f;
  EXPECT_EQ(write_glb(c, &none).code, ErrorCode::kInvalidArgument);
}

TEST(GltfIoRoundTrip, DracoRigidPartIsLossless) {
  SyntheticAssetOptions o;
  o.draco_rigid = true;
  const Asset a = make_synthetic_asset(o);
  std::vector<uint8_t> glb;
  const Asset b = round_trip(a, &glb);
  testing::expect_same_asset(a, b);
  const GlbParts p = GlbParts::split(glb);
  const auto& prim = p.json["meshes"][1]["primitives"][0];
  ASSERT_TRUE(prim.contains("extensions"));
  EXPECT_TRUE(prim["extensions"].contains("KHR_draco_mesh_compression"));
  EXPECT_FALSE(prim["attributes"].empty());
  // Draco only on the rigid primitive: the face primitive has morph targets and no Draco.
  EXPECT_FALSE(p.json["meshes"][0]["primitives"][0].contains("extensions"));
  EXPECT_EQ(p.json["extensionsRequired"], nlohmann::json::array({"KHR_draco_mesh_compression"}));
}

TEST(GltfIoRoundTrip, LargerAssetAndOtherExtensionsAreKept) {
  SyntheticAssetOptions o;
  o.prototype_count = 7;
  o.mode_count = 9;
  o.grid_columns = 13;
  o.grid_rows = 11;
  o.seed = 42;
  Asset a = make_synthetic_asset(o);
  a.other_extensions_json = R"({"EXT_vendor_thing":{"answer":42}})";
  std::vector<uint8_t> glb;
  const Asset b = round_trip(a, &glb);
  testing::expect_same_asset(a, b);
  const GlbParts p = GlbParts::split(glb);
  const auto used = p.json["extensionsUsed"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(used.begin(), used.end(), "EXT_vendor_thing"), used.end());
}

TEST(GltfIoRoundTrip, WrittenLayoutFollowsTheSpec) {
  const Asset a = make_synthetic_asset({});
  std::vector<uint8_t> glb;
  ASSERT_TRUE(write_glb(a, &glb).ok());
  GlbParts p = GlbParts::split(glb);
  const auto& j = p.json;
  // Extension in extensionsUsed only.
  const auto used = j["extensionsUsed"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(used.begin(), used.end(), "FACET_talking_head"), used.end());
  EXPECT_FALSE(j.contains("extensionsRequired"));
  // Face mesh: one POSITION target per mode with min/max, names in extras.
  const auto& face = j["meshes"][0];
  const auto& prim = face["primitives"][0];
  ASSERT_EQ(prim["targets"].size(), a.shape.mode_count);
  EXPECT_EQ(face["extras"]["targetNames"].size(), a.shape.mode_count);
  EXPECT_TRUE(prim["attributes"].contains("TEXCOORD_0"));
  EXPECT_TRUE(prim["attributes"].contains("TEXCOORD_1"));
  for (size_t k = 0; k < a.shape.mode_count; ++k) {
    const size_t acc = prim["targets"][k]["POSITION"].get<size_t>();
    ASSERT_TRUE(j["accessors"][acc].contains("min"));
    ASSERT_TRUE(j["accessors"][acc].contains("max"));
    // Target k = u_k * sqrt(lambda_k): check the first vertex's displacement.
    float d[3];
    std::memcpy(d, p.bin.data() + p.accessor_offset(acc), sizeof(d));
    const float sd = std::sqrt(a.shape.eigenvalues[k]);
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(d[c], a.shape.modes[k * 3 * a.shape.vertex_count + static_cast<size_t>(c)] * sd);
  }
  const size_t pos = prim["attributes"]["POSITION"].get<size_t>();
  EXPECT_TRUE(j["accessors"][pos].contains("min"));
  // Unlit material whose base colour is the reference frontal prototype.
  const auto& mat = j["materials"][prim["material"].get<size_t>()];
  EXPECT_TRUE(mat["extensions"].contains("KHR_materials_unlit"));
  const size_t tex = mat["pbrMetallicRoughness"]["baseColorTexture"]["index"].get<size_t>();
  EXPECT_EQ(j["textures"][tex]["source"].get<uint32_t>(),
            p.ext()["views"][0]["prototypes"][a.reference_prototype]["image"].get<uint32_t>());
  // Images: 2 N prototypes + 2 masks + 2 reference frames, all in buffer views.
  EXPECT_EQ(j["images"].size(), 2 * a.prototype_count + 4);
  for (const auto& im : j["images"]) EXPECT_TRUE(im.contains("bufferView"));
  // Two perspective cameras on nodes; yfov from fy.
  ASSERT_EQ(j["cameras"].size(), 2u);
  const double yfov = j["cameras"][0]["perspective"]["yfov"].get<double>();
  EXPECT_NEAR(yfov, 2 * std::atan(0.5 * a.cameras[0].image_height_px / a.cameras[0].fy_px), 1e-12);
  // The frontal camera node sits at the camera centre (0, 0, 0.6) looking down -Z: identity rotation.
  const auto& node = j["nodes"][p.ext()["cameras"][0]["node"].get<size_t>()];
  EXPECT_NEAR(node["translation"][2].get<double>(), 0.6, 1e-9);
  EXPECT_NEAR(std::fabs(node["rotation"][3].get<double>()), 1.0, 1e-9);
  // Bulk arrays live in accessors, not JSON arrays.
  EXPECT_TRUE(p.ext()["shape"]["eigenvalues"].is_number_unsigned());
  EXPECT_TRUE(p.ext()["phonemes"]["means"].is_number_unsigned());
  EXPECT_TRUE(p.ext()["views"][1]["vertices"].is_number_unsigned());
}

TEST(GltfIoRoundTrip, WriteIsDeterministic) {
  const Asset a = make_synthetic_asset({});
  std::vector<uint8_t> x, y;
  ASSERT_TRUE(write_glb(a, &x).ok());
  ASSERT_TRUE(write_glb(a, &y).ok());
  EXPECT_EQ(x, y);
}

TEST(GltfIoWrite, RejectsInconsistentAssets) {
  std::vector<uint8_t> glb;
  Asset a = make_synthetic_asset({});
  a.shape.eigenvalues.pop_back();
  EXPECT_EQ(write_glb(a, &glb).code, ErrorCode::kCountMismatch);
  EXPECT_TRUE(glb.empty());
  a = make_synthetic_asset({});
  a.shape.mean[4] = std::nanf("");
  EXPECT_EQ(write_glb(a, &glb).code, ErrorCode::kNonFinite);
  a = make_synthetic_asset({});
  a.shape.triangles[0] = a.shape.vertex_count;
  EXPECT_EQ(write_glb(a, &glb).code, ErrorCode::kIndexOutOfRange);
  a = make_synthetic_asset({});
  a.other_extensions_json = "[1,2]";
  EXPECT_EQ(write_glb(a, &glb).code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(write_glb(a, nullptr).code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace facet::format
