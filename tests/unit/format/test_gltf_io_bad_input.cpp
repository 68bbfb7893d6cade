// read_glb on bad input: one test per kind of damage; each must give its named error (with a
// pointer where one applies) and never crash or allocate without bound.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "facet/format/gltf_io.h"
#include "facet/format/synthetic_asset.h"
#include "facet/format/validate.h"
#include "format_test_support.h"

namespace facet::format {
namespace {

using testing::GlbParts;

std::vector<uint8_t> good_glb(bool draco = false) {
  SyntheticAssetOptions o;
  o.draco_rigid = draco;
  std::vector<uint8_t> glb;
  EXPECT_TRUE(write_glb(make_synthetic_asset(o), &glb).ok());
  return glb;
}

Error read(const std::vector<uint8_t>& glb) {
  Asset a;
  return read_glb(glb.data(), glb.size(), &a);
}

TEST(GltfIoBadInput, GoodFileReads) { EXPECT_TRUE(read(good_glb()).ok()); }

TEST(GltfIoBadInput, EmptyAndTiny) {
  EXPECT_EQ(read({}).code, ErrorCode::kNotGlb);
  EXPECT_EQ(read({'g', 'l', 'T', 'F', 2, 0}).code, ErrorCode::kTruncated);
  Asset a;
  EXPECT_EQ(read_glb(nullptr, 5, &a).code, ErrorCode::kInvalidArgument);
}

TEST(GltfIoBadInput, TruncatedAtEveryRegion) {
  const auto glb = good_glb();
  for (size_t cut : {size_t{12}, size_t{19}, size_t{100}, glb.size() / 2, glb.size() - 1}) {
    std::vector<uint8_t> t(glb.begin(), glb.begin() + static_cast<std::ptrdiff_t>(cut));
    const Error e = read(t);
    EXPECT_EQ(e.code, ErrorCode::kTruncated) << cut << ": " << e.to_string();
  }
}

TEST(GltfIoBadInput, WrongMagic) {
  auto glb = good_glb();
  glb[0] = 'x';
  const Error e = read(glb);
  EXPECT_EQ(e.code, ErrorCode::kNotGlb);
  EXPECT_NE(e.message.find("magic"), std::string::npos);
}

TEST(GltfIoBadInput, WrongContainerVersion) {
  auto glb = good_glb();
  glb[4] = 1;
  EXPECT_EQ(read(glb).code, ErrorCode::kNotGlb);
}

TEST(GltfIoBadInput, ChunkLengthBeyondTheFile) {
  auto glb = good_glb();
  testing::put_u32(&glb, 12, 0x7FFFFFF0);
  EXPECT_EQ(read(glb).code, ErrorCode::kTruncated);
}

TEST(GltfIoBadInput, HugeDeclaredFileLength) {
  auto glb = good_glb();
  testing::put_u32(&glb, 8, 0xFFFFFFF0);
  EXPECT_EQ(read(glb).code, ErrorCode::kLimitExceeded);
}

TEST(GltfIoBadInput, CorruptJson) {
  auto glb = good_glb();
  glb[20] = '[';
  glb[21] = '}';
  EXPECT_EQ(read(glb).code, ErrorCode::kJsonParse);
}

TEST(GltfIoBadInput, CorruptJsonSaysWhere) {
  // A byte well inside the chunk: the message names its line, column and byte in the chunk.
  GlbParts p = GlbParts::split(good_glb());
  std::string text = p.json.dump();
  const size_t at = text.find("\"asset\"");
  ASSERT_NE(at, std::string::npos);
  text[at] = '?';
  const Error e = read(p.join_text(text));
  EXPECT_EQ(e.code, ErrorCode::kJsonParse);
  const std::string want = "line 1, column " + std::to_string(at + 1) + " (byte " + std::to_string(at) + "): ";
  EXPECT_NE(e.message.find(want), std::string::npos) << e.message;
  // Bytes after the document: where they start.
  const std::string doc = p.json.dump();
  const Error tail = read(p.join_text(doc + " x"));
  EXPECT_EQ(tail.code, ErrorCode::kJsonParse);
  EXPECT_NE(tail.message.find("(byte " + std::to_string(doc.size() + 1) + ")"), std::string::npos) << tail.message;
}

TEST(GltfIoBadInput, JsonThatIsNotGltf) {
  GlbParts p = GlbParts::split(good_glb());
  EXPECT_EQ(read(p.join_text(R"({"hello":"world"})")).code, ErrorCode::kNotGltf);
  EXPECT_EQ(read(p.join_text("[1,2,3]")).code, ErrorCode::kNotGltf);
  p.json["asset"]["version"] = "1.0";
  EXPECT_EQ(read(p.join()).code, ErrorCode::kNotGltf);
}

TEST(GltfIoBadInput, DeeplyNestedJson) {
  GlbParts p = GlbParts::split(good_glb());
  std::string deep = R"({"asset":{"version":"2.0"},"x":)" + std::string(100000, '[') + std::string(100000, ']') + "}";
  EXPECT_EQ(read(p.join_text(deep)).code, ErrorCode::kLimitExceeded);
}

TEST(GltfIoBadInput, PlainGltfIsNotAFacetAsset) {
  GlbParts p = GlbParts::split(good_glb());
  p.json["extensions"].erase("FACET_talking_head");
  const Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kNotFacetAsset);
  EXPECT_NE(e.message.find("not a Facet asset"), std::string::npos);
  p.json.erase("extensions");
  EXPECT_EQ(read(p.join()).code, ErrorCode::kNotFacetAsset);
}

// A Draco-compressed primitive has no uncompressed fallback, so its extension must be required;
// and a reader refuses a file that requires an extension it does not support.
TEST(GltfIoBadInput, RequiredExtensions) {
  const GlbParts parts = GlbParts::split(good_glb(true));
  ASSERT_TRUE(read(parts.join()).ok());
  GlbParts p = parts;
  p.json.erase("extensionsRequired");
  Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kInvalidValue) << e.to_string();
  EXPECT_EQ(e.pointer, "/meshes/1/primitives/0/extensions");
  p = parts;
  p.json["extensionsRequired"] = nlohmann::json::array({"KHR_draco_mesh_compression", "EXT_unknown_thing"});
  e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kInvalidValue) << e.to_string();
  EXPECT_EQ(e.pointer, "/extensionsRequired/1");
  EXPECT_NE(e.message.find("EXT_unknown_thing"), std::string::npos) << e.message;
}

TEST(GltfIoBadInput, UnknownMajorVersion) {
  GlbParts p = GlbParts::split(good_glb());
  p.ext()["version"] = "2.0";
  const Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kUnsupportedVersion);
  EXPECT_EQ(e.pointer, "/extensions/FACET_talking_head/version");
  p.ext()["version"] = "one";
  EXPECT_EQ(read(p.join()).code, ErrorCode::kInvalidValue);
  // Leading zeros would make "1.03" and "1.3" the same version.
  for (const char* v : {"01.3", "1.03", "1.", ".3", "1.3.0", "1.+3", "1234567.0"}) {
    p.ext()["version"] = v;
    const Error ev = read(p.join());
    EXPECT_EQ(ev.code, ErrorCode::kInvalidValue) << v;
    EXPECT_NE(ev.message.find(std::string("is \"") + v + "\""), std::string::npos) << v << ": " << ev.message;
  }
  p.ext()["version"] = "1.0";
  EXPECT_TRUE(read(p.join()).ok());
  // A newer minor version is read.
  p.ext()["version"] = "1.7";
  Asset a;
  const auto glb = p.join();
  ASSERT_TRUE(read_glb(glb.data(), glb.size(), &a).ok());
  EXPECT_EQ(a.version_minor, 7u);
}

TEST(GltfIoBadInput, MissingExtensionProperty) {
  GlbParts p = GlbParts::split(good_glb());
  p.ext()["phonemes"].erase("classes");
  const Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kMissingProperty);
  EXPECT_EQ(e.pointer, "/extensions/FACET_talking_head/phonemes");
  EXPECT_NE(e.message.find("classes"), std::string::npos);
}

TEST(GltfIoBadInput, WrongPropertyType) {
  GlbParts p = GlbParts::split(good_glb());
  p.ext()["frameRate"] = "fast";
  const Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kInvalidValue);
  EXPECT_EQ(e.pointer, "/extensions/FACET_talking_head/frameRate");
}

TEST(GltfIoBadInput, OutOfRangeIndexInJson) {
  GlbParts p = GlbParts::split(good_glb());
  p.ext()["mesh"] = 99;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kIndexOutOfRange);
  p = GlbParts::split(good_glb());
  p.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 100000;
  const Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kIndexOutOfRange);
  EXPECT_EQ(e.pointer, "/meshes/0/primitives/0/attributes/POSITION");
  p = GlbParts::split(good_glb());
  p.json["images"][3]["bufferView"] = 5000;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kIndexOutOfRange);
  p = GlbParts::split(good_glb());
  p.ext()["views"][0]["mask"]["image"] = 5000;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kIndexOutOfRange);
}

TEST(GltfIoBadInput, OutOfRangeTriangleIndexInBinary) {
  GlbParts p = GlbParts::split(good_glb());
  const size_t acc = p.json["meshes"][0]["primitives"][0]["indices"].get<size_t>();
  ASSERT_EQ(p.json["accessors"][acc]["componentType"], 5123);
  const size_t at = p.accessor_offset(acc);
  p.bin[at] = 0xFF;
  p.bin[at + 1] = 0xFF;
  const Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kIndexOutOfRange);
  EXPECT_EQ(e.pointer, "/meshes/0/primitives/0/indices");
}

TEST(GltfIoBadInput, CountsDisagree) {
  GlbParts p = GlbParts::split(good_glb());
  p.ext()["shape"]["vertexCount"] = 62;
  Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kCountMismatch);
  p = GlbParts::split(good_glb());
  p.ext()["shape"]["modeCount"] = 2;
  e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kCountMismatch);
  EXPECT_EQ(e.pointer, "/meshes/0/primitives/0/targets");
  p = GlbParts::split(good_glb());
  p.ext()["prototypes"]["count"] = 5;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kCountMismatch);
  p = GlbParts::split(good_glb());
  p.ext()["phonemes"]["parameterCount"] = 8;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kCountMismatch);
}

TEST(GltfIoBadInput, HugeDeclaredSizes) {
  GlbParts p = GlbParts::split(good_glb());
  p.ext()["shape"]["vertexCount"] = 4000000000u;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kLimitExceeded);
  p = GlbParts::split(good_glb());
  p.json["accessors"][0]["count"] = 4000000000u;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kLimitExceeded);
  p = GlbParts::split(good_glb());
  p.json["accessors"][0]["count"] = 100000000u;  // within the limit but beyond its buffer view
  Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kIndexOutOfRange);
  EXPECT_EQ(e.pointer, "/accessors/0/count");
  p = GlbParts::split(good_glb());
  p.json["buffers"][0]["byteLength"] = 900000000u;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kTruncated);
  p = GlbParts::split(good_glb());
  p.json["bufferViews"][0]["byteLength"] = 900000000u;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kIndexOutOfRange);
  p = GlbParts::split(good_glb());
  p.ext()["views"][0]["prototypes"][0]["width"] = 1000000;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kLimitExceeded);
  p = GlbParts::split(good_glb());
  p.ext()["prototypes"]["count"] = 1u << 30;
  EXPECT_EQ(read(p.join()).code, ErrorCode::kLimitExceeded);
}

TEST(GltfIoBadInput, NaNInBinaryData) {
  GlbParts p = GlbParts::split(good_glb());
  const size_t acc = p.ext()["shape"]["eigenvalues"].get<size_t>();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(p.bin.data() + p.accessor_offset(acc) + 4, &nan, 4);
  const Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kNonFinite);
  EXPECT_NE(e.message.find("element 1"), std::string::npos) << e.message;
}

TEST(GltfIoBadInput, JsonCannotSmuggleInfinity) {
  GlbParts p = GlbParts::split(good_glb());
  // JSON has no NaN literal, and a number that overflows a double is refused by the parser.
  std::string text = p.json.dump();
  const std::string key = "\"scale\":";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  const size_t end = text.find_first_of(",}", at + key.size());
  text.replace(at + key.size(), end - at - key.size(), "1e999");
  const Error e = read(p.join_text(text));
  EXPECT_EQ(e.code, ErrorCode::kJsonParse);
}

TEST(GltfIoBadInput, ImageOfWrongSizeReadsButDoesNotValidate) {
  GlbParts p = GlbParts::split(good_glb());
  p.ext()["views"][0]["prototypes"][1]["width"] = 65;
  Asset a;
  const auto glb = p.join();
  ASSERT_TRUE(read_glb(glb.data(), glb.size(), &a).ok());
  const ValidationReport r = validate(a);
  ASSERT_GE(r.num_errors(), 1);
  bool found = false;
  for (const auto& m : r.messages)
    found = found || (m.code == "FACET_IMAGE_SIZE_MISMATCH" && m.pointer == "/extensions/FACET_talking_head/views/0/prototypes/1");
  EXPECT_TRUE(found) << r.to_text();
}

TEST(GltfIoBadInput, ANegativeEigenvalueIsNamedAsSuch) {
  // Only the eigenvalue changes, so its morph target no longer equals mode * sqrt(eigenvalue);
  // the cause to name is the eigenvalue (the validator's code), not a morph target mismatch.
  GlbParts p = GlbParts::split(good_glb());
  const size_t acc = p.ext()["shape"]["eigenvalues"].get<size_t>();
  const float minus_one = -1.0f;
  std::memcpy(p.bin.data() + p.accessor_offset(acc), &minus_one, 4);
  Asset a;
  const auto glb = p.join();
  const Error e = read_glb(glb.data(), glb.size(), &a);
  ASSERT_TRUE(e.ok()) << e.to_string();
  const ValidationReport r = validate(a);
  bool found = false;
  for (const auto& m : r.messages)
    found = found || (m.code == "FACET_EIGENVALUE_NOT_POSITIVE" && m.pointer == "/extensions/FACET_talking_head/shape/eigenvalues");
  EXPECT_TRUE(found) << r.to_text();
}

TEST(GltfIoBadInput, CorruptImageBytesReadButDoNotValidate) {
  GlbParts p = GlbParts::split(good_glb());
  const size_t img = p.ext()["views"][1]["mask"]["image"].get<size_t>();
  const size_t view = p.json["images"][img]["bufferView"].get<size_t>();
  const size_t off = p.json["bufferViews"][view]["byteOffset"].get<size_t>();
  for (size_t i = 40; i < 80; ++i) p.bin[off + i] ^= 0x5A;
  Asset a;
  const auto glb = p.join();
  ASSERT_TRUE(read_glb(glb.data(), glb.size(), &a).ok());
  const ValidationReport r = validate(a);
  bool found = false;
  for (const auto& m : r.messages) found = found || m.code == "FACET_IMAGE_UNDECODABLE";
  EXPECT_TRUE(found) << r.to_text();
}

TEST(GltfIoBadInput, ExternalUrisAreRefused) {
  GlbParts p = GlbParts::split(good_glb());
  p.json["buffers"][0]["uri"] = "../../etc/passwd";
  EXPECT_EQ(read(p.join()).code, ErrorCode::kInvalidValue);
  p = GlbParts::split(good_glb());
  p.json["images"][0]["uri"] = "secret.png";
  EXPECT_EQ(read(p.join()).code, ErrorCode::kInvalidValue);
}

TEST(GltfIoBadInput, WrongAccessorTypeForAnExtensionArray) {
  GlbParts p = GlbParts::split(good_glb());
  p.ext()["shape"]["eigenvalues"] = p.ext()["views"][0]["vertices"];
  const Error e = read(p.join());
  EXPECT_NE(e.code, ErrorCode::kOk);
  EXPECT_NE(e.message.find("eigenvalues"), std::string::npos) << e.to_string();
}

TEST(GltfIoBadInput, CorruptDracoStreamIsAnErrorNotSilence) {
  GlbParts p = GlbParts::split(good_glb(true));
  const auto& d = p.json["meshes"][1]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"];
  const size_t view = d["bufferView"].get<size_t>();
  const size_t off = p.json["bufferViews"][view]["byteOffset"].get<size_t>();
  const size_t len = p.json["bufferViews"][view]["byteLength"].get<size_t>();
  // Garbage after the header (raw float payloads may still decode to other numbers, so the
  // connectivity and header are what is damaged here) and a truncated stream.
  for (size_t i = 4; i < len / 2; ++i) p.bin[off + i] = static_cast<uint8_t>(i * 31);
  Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kDracoDecode) << e.to_string();
  p = GlbParts::split(good_glb(true));
  p.json["bufferViews"][view]["byteLength"] = len / 2;
  e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kDracoDecode) << e.to_string();
  // An attribute id the stream does not have.
  p = GlbParts::split(good_glb(true));
  p.json["meshes"][1]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["TEXCOORD_1"] = 77;
  const Error e2 = read(p.join());
  EXPECT_EQ(e2.code, ErrorCode::kDracoDecode) << e2.to_string();
}

TEST(GltfIoBadInput, EveryPrefixOfAGoodFileFailsCleanly) {
  const auto glb = good_glb();
  for (size_t n = 0; n < glb.size(); n += 97) {
    std::vector<uint8_t> t(glb.begin(), glb.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_FALSE(read(t).ok()) << n;
  }
}

TEST(GltfIoBadInput, ByteFlipsNeverCrash) {
  const auto glb = good_glb();
  uint64_t s = 12345;
  for (int i = 0; i < 300; ++i) {
    auto m = glb;
    for (int k = 0; k < 4; ++k) {
      s = s * 6364136223846793005ull + 1442695040888963407ull;
      m[(s >> 33) % m.size()] ^= static_cast<uint8_t>(1u << ((s >> 20) & 7));
    }
    Asset a;
    const Error e = read_glb(m.data(), m.size(), &a);
    if (e.ok()) (void)validate(a);  // a flip inside image data or a float may still read
  }
  SUCCEED();
}

}  // namespace
}  // namespace facet::format
