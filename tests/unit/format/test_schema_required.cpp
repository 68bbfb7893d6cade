// The extension's JSON schemas and the reader agree: for every property a schema lists as
// required (also conditionally: "then.required", "dependentRequired") the golden asset is copied
// with that one property deleted, and read_glb must refuse the copy with MISSING_PROPERTY, a JSON
// pointer to the object that lost it, and the property's name in the message.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facet/format/gltf_io.h"
#include "format_test_support.h"

namespace facet::format {
namespace {

using nlohmann::json;
using testing::GlbParts;

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

json load_schema(const std::string& name) {
  std::ifstream f(std::string(FACET_SCHEMA_DIR) + "/" + name);
  EXPECT_TRUE(f.good()) << name;
  return json::parse(f, nullptr, false);
}

struct Case {
  std::string object_pointer;   // JSON pointer of the object holding the property
  std::string property;
};

// Resolves a {"$ref": "x.schema.json"} (directly or inside allOf) to the schema it names.
json resolve(const json& s) {
  if (s.contains("$ref")) return load_schema(s["$ref"].get<std::string>());
  return s;
}

void collect(const json& schema_in, const json& instance, const std::string& ptr, std::vector<Case>* cases) {
  const json schema = resolve(schema_in);
  if (!instance.is_object()) return;
  auto add_all = [&](const json& list) {
    for (const auto& name : list) cases->push_back({ptr, name.get<std::string>()});
  };
  if (schema.contains("required")) add_all(schema["required"]);
  if (schema.contains("then") && schema["then"].contains("required")) add_all(schema["then"]["required"]);  // golden meets every "if"
  if (schema.contains("dependentRequired"))
    for (auto it = schema["dependentRequired"].begin(); it != schema["dependentRequired"].end(); ++it)
      if (instance.contains(it.key())) add_all(it.value());
  if (!schema.contains("properties")) return;
  for (auto it = schema["properties"].begin(); it != schema["properties"].end(); ++it) {
    if (!instance.contains(it.key())) continue;
    const json& sub = it.value();
    const json& value = instance[it.key()];
    const std::string child = ptr + "/" + it.key();
    if (sub.contains("$ref")) {
      collect(sub, value, child, cases);
    } else if (sub.value("type", "") == "array" && sub.contains("items") && sub["items"].contains("$ref") && value.is_array()) {
      for (size_t i = 0; i < value.size(); ++i) collect(sub["items"], value[i], child + "/" + std::to_string(i), cases);
    }
  }
}

TEST(SchemaRequired, EveryRequiredPropertyIsEnforcedByTheReader) {
  const std::vector<uint8_t> golden = read_bytes(FACET_GOLDEN_ASSET);
  ASSERT_FALSE(golden.empty());
  Asset a;
  ASSERT_TRUE(read_glb(golden.data(), golden.size(), &a).ok());
  const GlbParts parts = GlbParts::split(golden);
  const std::string root = "/extensions/FACET_talking_head";
  std::vector<Case> cases;
  collect(load_schema("FACET_talking_head.schema.json"), parts.json["extensions"]["FACET_talking_head"], root, &cases);
  // 10 root + shape 5 + rigid 1 + 3 dependent + 2 x 8 camera + 2 x (9 view + 4 x (2 + N) images)
  // + prototypes 3 + phonemes 7 + inventory 2 per symbol: far more than 100.
  EXPECT_GT(cases.size(), 100u);
  for (const Case& c : cases) {
    GlbParts p = parts;
    json& obj = p.json.at(json::json_pointer(c.object_pointer));
    ASSERT_TRUE(obj.contains(c.property)) << c.object_pointer << " " << c.property;
    obj.erase(c.property);
    const std::vector<uint8_t> bad = p.join();
    Asset out;
    const Error e = read_glb(bad.data(), bad.size(), &out);
    EXPECT_EQ(e.code, ErrorCode::kMissingProperty) << "deleting " << c.object_pointer << "/" << c.property << ": " << e.to_string();
    EXPECT_EQ(e.pointer, c.object_pointer) << "deleting " << c.property << ": " << e.to_string();
    EXPECT_NE(e.message.find("'" + c.property + "'"), std::string::npos) << e.to_string();
  }
}

// The schema's limits are the reader's: a few values just outside them are refused with the
// code the error matrix (docs/errors.md) names.
TEST(SchemaRequired, SchemaLimitsAreTheReadersLimits) {
  const std::vector<uint8_t> golden = read_bytes(FACET_GOLDEN_ASSET);
  const GlbParts parts = GlbParts::split(golden);
  const json shape = load_schema("shape.schema.json");
  const json view = load_schema("view.schema.json");
  const json image = load_schema("imageRef.schema.json");
  struct Edit {
    std::string pointer;
    json value;
    ErrorCode code;
  };
  const std::string x = "/extensions/FACET_talking_head";
  const std::vector<Edit> edits = {
      {x + "/shape/vertexCount", shape["properties"]["vertexCount"]["maximum"].get<uint64_t>() + 1, ErrorCode::kLimitExceeded},
      {x + "/shape/modeCount", shape["properties"]["modeCount"]["maximum"].get<uint64_t>() + 1, ErrorCode::kLimitExceeded},
      {x + "/views/0/size/0", view["properties"]["size"]["items"]["maximum"].get<uint64_t>() + 1, ErrorCode::kLimitExceeded},
      {x + "/views/0/mask/width", image["properties"]["width"]["maximum"].get<uint64_t>() + 1, ErrorCode::kLimitExceeded},
      {x + "/views/0/mask/channels", image["properties"]["channels"]["maximum"].get<uint64_t>() + 1, ErrorCode::kInvalidValue},
      {x + "/views/1/texcoord", 0, ErrorCode::kInvalidValue},
      {x + "/views/0/scale", 0.0, ErrorCode::kInvalidValue},
      {x + "/frameRate", 1000.5, ErrorCode::kInvalidValue},
      {x + "/version", "1", ErrorCode::kInvalidValue},
      {x + "/version", "2.0", ErrorCode::kUnsupportedVersion},
      {x + "/phonemes/smoothnessOrder", 3, ErrorCode::kInvalidValue},
      {x + "/cameras/0/focalLength/1", -1.0, ErrorCode::kInvalidValue},
  };
  for (const Edit& ed : edits) {
    GlbParts p = parts;
    p.json.at(json::json_pointer(ed.pointer)) = ed.value;
    const std::vector<uint8_t> bad = p.join();
    Asset out;
    const Error e = read_glb(bad.data(), bad.size(), &out);
    EXPECT_EQ(e.code, ed.code) << ed.pointer << " = " << ed.value.dump() << ": " << e.to_string();
  }
}

// extensionsUsed only: missing from extensionsUsed or present in extensionsRequired is refused.
TEST(SchemaRequired, ExtensionIsInExtensionsUsedOnly) {
  const GlbParts parts = GlbParts::split(read_bytes(FACET_GOLDEN_ASSET));
  GlbParts p = parts;
  p.json["extensionsUsed"] = json::array({"KHR_materials_unlit"});
  std::vector<uint8_t> bad = p.join();
  Asset out;
  Error e = read_glb(bad.data(), bad.size(), &out);
  EXPECT_EQ(e.code, ErrorCode::kMissingProperty) << e.to_string();
  EXPECT_EQ(e.pointer, "/extensionsUsed");
  p = parts;
  p.json["extensionsRequired"] = json::array({"FACET_talking_head"});
  bad = p.join();
  e = read_glb(bad.data(), bad.size(), &out);
  EXPECT_EQ(e.code, ErrorCode::kInvalidValue) << e.to_string();
  EXPECT_EQ(e.pointer, "/extensionsRequired");
}

// A plain glTF viewer shows morph target k with weight s_k; the runtime uses u_k sqrt(lambda_k).
// The reader refuses an asset whose morph targets disagree with its modes.
TEST(SchemaRequired, MorphTargetsMustBeScaledModes) {
  GlbParts p = GlbParts::split(read_bytes(FACET_GOLDEN_ASSET));
  const size_t acc = p.json["meshes"][0]["primitives"][0]["targets"][1]["POSITION"].get<size_t>();
  float v = 0;
  std::memcpy(&v, p.bin.data() + p.accessor_offset(acc) + 8, 4);
  v += 0.001f;  // 1 mm off
  std::memcpy(p.bin.data() + p.accessor_offset(acc) + 8, &v, 4);
  const std::vector<uint8_t> bad = p.join();
  Asset out;
  const Error e = read_glb(bad.data(), bad.size(), &out);
  EXPECT_EQ(e.code, ErrorCode::kInvalidValue) << e.to_string();
  EXPECT_EQ(e.pointer, "/meshes/0/primitives/0/targets/1/POSITION");
}

}  // namespace
}  // namespace facet::format
