// The bad-input matrix (docs/errors.md): every error code of facet::format and facet::sdk that a
// caller can provoke is provoked here, and its code and message checked. The last tests check
// that docs/errors.md names every code, so a new code cannot be added without its line there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facet/alignment.h"
#include "facet/avatar.hpp"
#include "facet/evaluate.hpp"
#include "facet/facet.h"
#include "facet/format/gltf_io.h"
#include "facet/format/image_codec.h"
#include "facet/format/synthetic_asset.h"
#include "facet/format/validate.h"
#include "facet/plan.hpp"
#include "facet/synthesize.hpp"
#include "facet/workspace.hpp"
#include "format_test_support.h"

namespace facet {
namespace {

using format::ErrorCode;
using format::testing::GlbParts;
using nlohmann::json;

std::vector<uint8_t> golden() {
  std::ifstream f(FACET_GOLDEN_ASSET, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

format::Error read(const std::vector<uint8_t>& b) {
  format::Asset a;
  return format::read_glb(b.data(), b.size(), &a);
}

std::vector<uint8_t> edited(const std::function<void(GlbParts&)>& edit) {
  GlbParts p = GlbParts::split(golden());
  edit(p);
  return p.join();
}

std::string text_of(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void expect_error(const format::Error& e, ErrorCode code, const std::string& in_message, const std::string& pointer = "*") {
  EXPECT_EQ(e.code, code) << e.to_string();
  EXPECT_NE(e.message.find(in_message), std::string::npos) << "message: " << e.message << "\nexpected to contain: " << in_message;
  if (pointer != "*") {
    EXPECT_EQ(e.pointer, pointer) << e.to_string();
  }
  EXPECT_NE(e.to_string().find(format::error_code_name(code)), std::string::npos);
}

// ---------------------------------------------------------------- format::ErrorCode (read_glb)

TEST(ErrorMatrixFormat, IoError) {
  format::Asset a;
  const format::Error e = format::read_glb_file(std::string(FACET_TEST_TMP_DIR) + "/no_such_file.glb", &a);
  expect_error(e, ErrorCode::kIoError, "cannot open");
  EXPECT_NE(e.pointer.find("no_such_file.glb"), std::string::npos) << e.to_string();
}

TEST(ErrorMatrixFormat, NotGlb) {
  const std::string s = "this is a text file, not a glb";
  expect_error(read({s.begin(), s.end()}), ErrorCode::kNotGlb, "magic", "glb:0");
}

TEST(ErrorMatrixFormat, Truncated) {
  std::vector<uint8_t> b = golden();
  b.resize(b.size() / 2);
  expect_error(read(b), ErrorCode::kTruncated, "declares", "glb:8");
}

TEST(ErrorMatrixFormat, JsonParse) {
  GlbParts p = GlbParts::split(golden());
  expect_error(read(p.join_text("{\"asset\": [1, 2,")), ErrorCode::kJsonParse, "not valid JSON", "glb:json");
}

TEST(ErrorMatrixFormat, NotGltf) {
  GlbParts p = GlbParts::split(golden());
  expect_error(read(p.join_text("{\"hello\": 1}")), ErrorCode::kNotGltf, "not a glTF", "/asset");
}

TEST(ErrorMatrixFormat, NotFacetAsset) {
  expect_error(read(edited([](GlbParts& p) { p.json["extensions"].erase("FACET_talking_head"); })), ErrorCode::kNotFacetAsset,
               "not a Facet asset", "/extensions");
}

TEST(ErrorMatrixFormat, UnsupportedVersion) {
  expect_error(read(edited([](GlbParts& p) { p.ext()["version"] = "2.0"; })), ErrorCode::kUnsupportedVersion, "2.0",
               "/extensions/FACET_talking_head/version");
}

TEST(ErrorMatrixFormat, MissingProperty) {
  expect_error(read(edited([](GlbParts& p) { p.ext().erase("phonemes"); })), ErrorCode::kMissingProperty, "'phonemes'",
               "/extensions/FACET_talking_head");
}

TEST(ErrorMatrixFormat, InvalidValue) {
  expect_error(read(edited([](GlbParts& p) { p.ext()["frameRate"] = -25; })), ErrorCode::kInvalidValue, "frameRate",
               "/extensions/FACET_talking_head/frameRate");
}

TEST(ErrorMatrixFormat, IndexOutOfRange) {
  expect_error(read(edited([](GlbParts& p) { p.ext()["views"][0]["vertices"] = 9999; })), ErrorCode::kIndexOutOfRange,
               "above the maximum", "/extensions/FACET_talking_head/views/0/vertices");
}

TEST(ErrorMatrixFormat, CountMismatch) {
  expect_error(read(edited([](GlbParts& p) { p.ext()["prototypes"]["frameIds"].erase(0); })), ErrorCode::kCountMismatch,
               "frameIds", "/extensions/FACET_talking_head/prototypes/frameIds");
}

TEST(ErrorMatrixFormat, LimitExceeded) {
  expect_error(read(edited([](GlbParts& p) { p.ext()["shape"]["vertexCount"] = 4000000000u; })), ErrorCode::kLimitExceeded,
               "above the maximum", "/extensions/FACET_talking_head/shape/vertexCount");
}

TEST(ErrorMatrixFormat, NonFinite) {
  const std::vector<uint8_t> b = edited([](GlbParts& p) {
    const size_t acc = p.ext()["phonemes"]["variances"].get<size_t>();
    const float inf = std::numeric_limits<float>::infinity();
    std::memcpy(p.bin.data() + p.accessor_offset(acc) + 8, &inf, 4);
  });
  expect_error(read(b), ErrorCode::kNonFinite, "element 2");
}

TEST(ErrorMatrixFormat, InvalidArgument) {
  const std::vector<uint8_t> b = golden();
  expect_error(format::read_glb(b.data(), b.size(), nullptr), ErrorCode::kInvalidArgument, "null");
}

TEST(ErrorMatrixFormat, DracoDecode) {
  format::SyntheticAssetOptions o;
  o.draco_rigid = true;
  std::vector<uint8_t> glb;
  ASSERT_TRUE(format::write_glb(format::make_synthetic_asset(o), &glb).ok());
  GlbParts p = GlbParts::split(glb);
  const size_t view = p.json["meshes"][1]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"].get<size_t>();
  const size_t len = p.json["bufferViews"][view]["byteLength"].get<size_t>();
  p.json["bufferViews"][view]["byteLength"] = len / 2;  // a stream cut in half
  const format::Error e = read(p.join());
  EXPECT_EQ(e.code, ErrorCode::kDracoDecode) << e.to_string();
  EXPECT_NE(e.message.find("Draco"), std::string::npos) << e.message;
}

// ------------------------------------------------------- format::ErrorCode (images, writer)

format::Image golden_prototype() {
  format::Asset a;
  const std::vector<uint8_t> b = golden();
  EXPECT_TRUE(format::read_glb(b.data(), b.size(), &a).ok());
  return a.views[0].prototypes[0];
}

TEST(ErrorMatrixFormat, ImageDecode) {
  format::Image im = golden_prototype();
  im.encoded.resize(12);  // the PNG signature and no header
  std::vector<uint8_t> px;
  expect_error(format::decode_image(im, &px), ErrorCode::kImageDecode, "does not parse");
}

TEST(ErrorMatrixFormat, ImageSize) {
  format::Image im = golden_prototype();
  im.width_px += 1;
  std::vector<uint8_t> px;
  expect_error(format::decode_image(im, &px), ErrorCode::kImageSize, "declared 65x48");
  EXPECT_TRUE(px.empty());
}

// A PNG header that claims 16384 x 16384 pixels in a file of under a kilobyte: refused before
// the decoder allocates the 768 MiB its pixels would need.
TEST(ErrorMatrixFormat, TinyFileCannotAskForGigabytes) {
  format::Image im = golden_prototype();
  ASSERT_GT(im.encoded.size(), 24u);
  im.encoded.resize(std::min<size_t>(im.encoded.size(), 900));
  for (size_t at : {size_t{16}, size_t{20}}) {  // IHDR width and height, big endian
    im.encoded[at] = 0, im.encoded[at + 1] = 0, im.encoded[at + 2] = 0x40, im.encoded[at + 3] = 0;
  }
  im.width_px = im.height_px = 16384;
  std::vector<uint8_t> px;
  expect_error(format::decode_image(im, &px), ErrorCode::kLimitExceeded, "cannot hold 16384x16384");
}

TEST(ErrorMatrixFormat, WriterCountMismatchAndNonFinite) {
  format::Asset a = format::make_synthetic_asset({});
  a.shape.eigenvalues.pop_back();
  std::vector<uint8_t> out;
  expect_error(format::write_glb(a, &out), ErrorCode::kCountMismatch, "shape.eigenvalues");
  EXPECT_TRUE(out.empty());
  a = format::make_synthetic_asset({});
  a.shape.mean[4] = std::numeric_limits<float>::quiet_NaN();
  expect_error(format::write_glb(a, &out), ErrorCode::kNonFinite, "NaN");
}

TEST(ErrorMatrixFormat, StringsThatAreNotUtf8) {
  format::Asset a = format::make_synthetic_asset({});
  a.subject.name = "bad \xff\xfe name";
  std::vector<uint8_t> out;
  expect_error(format::write_glb(a, &out), ErrorCode::kInvalidArgument, "not valid UTF-8");
  EXPECT_TRUE(out.empty());
  format::ValidationReport r;
  r.add("FACET_X", format::Severity::kError, "/p", "quoted \xf0\x0a bytes");
  std::string j;
  EXPECT_NO_THROW(j = r.to_json());
  EXPECT_NE(j.find("\"numErrors\": 1"), std::string::npos) << j;
}

// ------------------------------------------------------------- validator issue codes

struct ValidatorCase {
  const char* code;
  format::Severity severity;
  std::function<void(format::Asset&)> edit;
  std::string pointer;
  std::string in_message;
};

TEST(ErrorMatrixValidator, EveryIssueCode) {
  const std::string x = "/extensions/FACET_talking_head";
  const std::vector<ValidatorCase> cases = {
      {"FACET_VERSION_UNSUPPORTED", format::Severity::kError, [](format::Asset& a) { a.version_major = 2; }, x + "/version", "not supported"},
      {"FACET_VERSION_UNSUPPORTED", format::Severity::kWarning, [](format::Asset& a) { a.version_minor = 7; }, x + "/version", "newer minor"},
      {"FACET_EMPTY", format::Severity::kError, [](format::Asset& a) { a.shape.triangles.clear(); }, "/meshes/0/primitives/0/indices", "no triangles"},
      {"FACET_COUNT_MISMATCH", format::Severity::kError, [](format::Asset& a) { a.shape.eigenvalues.pop_back(); }, x + "/shape/eigenvalues", "holds 2 values, expected 3"},
      {"FACET_INDEX_OUT_OF_RANGE", format::Severity::kError, [](format::Asset& a) { a.shape.triangles[4] = 9999; }, "/meshes/0/primitives/0/indices", "index 9999 at position 4"},
      {"FACET_NON_FINITE", format::Severity::kError, [](format::Asset& a) { a.shape.mean[7] = std::numeric_limits<float>::infinity(); }, "/meshes/0/primitives/0/attributes/POSITION", "value 7 is NaN or infinite"},
      {"FACET_MODES_NOT_ORTHONORMAL", format::Severity::kError, [](format::Asset& a) { a.shape.modes[5] += 0.5f; }, x + "/shape/modes", "deviates"},
      {"FACET_EIGENVALUE_NOT_POSITIVE", format::Severity::kError, [](format::Asset& a) { a.shape.eigenvalues[2] = -1e-6f; }, x + "/shape/eigenvalues", "eigenvalue 2 is"},
      {"FACET_EIGENVALUES_NOT_SORTED", format::Severity::kError, [](format::Asset& a) { std::swap(a.shape.eigenvalues[0], a.shape.eigenvalues[1]); }, x + "/shape/eigenvalues", "is larger than eigenvalue 0"},
      {"FACET_LAYOUT_INCOMPLETE", format::Severity::kError, [](format::Asset& a) { a.views[1].triangles.clear(); }, x + "/views/1/triangles", "no triangle is visible"},
      {"FACET_LAYOUT_OUT_OF_BOUNDS", format::Severity::kWarning, [](format::Asset& a) { a.views[0].vertices_px[6] = -3.0f; }, x + "/views/0/vertices", "vertex 3"},
      {"FACET_VARIANCE_NOT_POSITIVE", format::Severity::kError, [](format::Asset& a) { a.phonemes.variances[3] = 0.0f; }, x + "/phonemes/variances", "has variance 0"},
      {"FACET_PHONEME_TABLE_INCOMPLETE", format::Severity::kError, [](format::Asset& a) { a.phonemes.inventory.clear(); }, x + "/phonemes/inventory", "inventory is empty"},
      {"FACET_IMAGE_UNDECODABLE", format::Severity::kError, [](format::Asset& a) { a.views[0].prototypes[1].encoded.resize(12); }, x + "/views/0/prototypes/1", "prototype 1"},
      {"FACET_IMAGE_SIZE_MISMATCH", format::Severity::kError, [](format::Asset& a) { a.views[1].mask.width_px = 63; }, x + "/views/1/mask", "declared 63x48"},
      {"FACET_CAMERA_INVALID", format::Severity::kError, [](format::Asset& a) { a.cameras[1].R[0] = 2.0; }, x + "/cameras/1/rotation", "not a proper rotation"},
      {"FACET_VALUE_INVALID", format::Severity::kError, [](format::Asset& a) { a.frame_rate_hz = 0.0f; }, x + "/frameRate", "frame rate must be positive"},
      {"FACET_TEXTURE_WEIGHTS_NOT_NORMALIZED", format::Severity::kWarning, [](format::Asset& a) { a.phonemes.means[a.shape.mode_count] += 0.5f; }, x + "/phonemes/means", "sum to"},
      {"FACET_LANDMARK_ID_INVALID", format::Severity::kError, [](format::Asset& a) { a.shape.landmark_ids[0] = 99; }, x + "/shape/landmarkIds", "landmark id 99"},
      {"FACET_TRIANGLE_DEGENERATE", format::Severity::kWarning, [](format::Asset& a) { a.shape.triangles[1] = a.shape.triangles[0]; }, "/meshes/0/primitives/0/indices", "repeats a vertex"},
  };
  for (const ValidatorCase& c : cases) {
    format::Asset a = format::make_synthetic_asset({});
    c.edit(a);
    const format::ValidationReport r = format::validate(a);
    bool found = false;
    for (const auto& m : r.messages)
      found = found || (m.code == c.code && m.severity == c.severity && m.pointer == c.pointer && m.message.find(c.in_message) != std::string::npos);
    EXPECT_TRUE(found) << c.code << " at " << c.pointer << " containing '" << c.in_message << "' not in:\n" << r.to_text();
  }
}

TEST(ErrorMatrixValidator, ReadErrorsAreReportedUnderTheirCodeName) {
  const std::vector<uint8_t> b = edited([](GlbParts& p) { p.ext()["version"] = "9.1"; });
  const format::Error e = read(b);
  const format::ValidationReport r = format::report_from_read_error(e);
  ASSERT_EQ(r.messages.size(), 1u);
  EXPECT_EQ(r.messages[0].code, "UNSUPPORTED_VERSION");
  EXPECT_EQ(r.messages[0].pointer, "/extensions/FACET_talking_head/version");
}

// ------------------------------------------------------------------- facet::Status (SDK)

class ErrorMatrixSdk : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::vector<uint8_t> b = golden();
    ASSERT_TRUE(Avatar::load_bytes(b.data(), b.size(), &avatar).ok());
    workspace = Workspace(avatar);
    shape.assign(avatar.shape_mode_count(), 0.0f);
    texture.assign(avatar.prototype_count(), 0.0f);
    texture[0] = 1.0f;
    job.avatar = &avatar;
    job.shape = shape;
    job.texture = texture;
    job.camera = avatar.capture_camera(0);
    job.workspace = workspace.bytes();
  }
  void expect_job(Status want, const std::string& in_error) {
    EXPECT_EQ(job.Run(), want) << job.error;
    EXPECT_NE(std::string(job.error).find(in_error), std::string::npos) << job.error;
  }
  Avatar avatar;
  Workspace workspace;
  std::vector<float> shape, texture;
  EvaluateJob job;
};

TEST_F(ErrorMatrixSdk, OkFrameFirst) { expect_job(Status::kOk, ""); }

TEST_F(ErrorMatrixSdk, InvalidArgument) {
  job.avatar = nullptr;
  expect_job(Status::kInvalidArgument, "avatar is null");
}

TEST_F(ErrorMatrixSdk, BufferSize) {
  std::vector<float> wrong(3 * avatar.vertex_count() + 1);
  job.model_vertices = wrong;
  expect_job(Status::kBufferSize, "model_vertices");
}

TEST_F(ErrorMatrixSdk, NonFinite) {
  job.pose.yaw_rad = std::numeric_limits<float>::quiet_NaN();
  expect_job(Status::kNonFinite, "pose");
}

TEST_F(ErrorMatrixSdk, WorkspaceTooSmall) {
  job.workspace = Span<std::byte>(workspace.bytes().data, workspace.bytes().size / 2);
  expect_job(Status::kWorkspaceTooSmall, "workspace");
}

TEST_F(ErrorMatrixSdk, SynthesizeBufferSize) {
  SynthesizeJob s;
  s.avatar = &avatar;
  s.shape = shape;
  s.texture = texture;
  s.camera = avatar.capture_camera(0);
  s.workspace = workspace.bytes();
  std::vector<uint8_t> px(10);
  s.pixels = px;
  EXPECT_EQ(s.Run(), Status::kBufferSize);
  EXPECT_NE(std::string(s.error).find("pixels"), std::string::npos) << s.error;
}

TEST_F(ErrorMatrixSdk, InvalidAsset) {
  format::Asset a = format::make_synthetic_asset({});
  std::swap(a.shape.eigenvalues[0], a.shape.eigenvalues[1]);
  Avatar bad;
  const Error e = Avatar::create(a, &bad);
  EXPECT_EQ(e.status, Status::kInvalidAsset);
  EXPECT_NE(e.message.find("FACET_EIGENVALUES_NOT_SORTED"), std::string::npos) << e.message;
  EXPECT_FALSE(bad.loaded());
}

TEST_F(ErrorMatrixSdk, IoError) {
  Avatar a;
  const Error e = Avatar::load_file(std::string(FACET_TEST_TMP_DIR) + "/missing.glb", &a);
  EXPECT_EQ(e.status, Status::kIoError);
  EXPECT_NE(e.message.find("missing.glb"), std::string::npos) << e.message;
}

TEST_F(ErrorMatrixSdk, ParseError) {
  const std::vector<uint8_t> b = edited([](GlbParts& p) { p.json["extensions"].erase("FACET_talking_head"); });
  Avatar a;
  const Error e = Avatar::load_bytes(b.data(), b.size(), &a);
  EXPECT_EQ(e.status, Status::kParseError);
  EXPECT_NE(e.message.find("NOT_FACET_ASSET"), std::string::npos) << e.message;
  // An alignment that does not parse is a parse error too, naming file and line.
  const std::string lab = std::string(FACET_TEST_TMP_DIR) + "/bad.lab";
  std::ofstream(lab) << "0 100000 sil\nthis is not a label line\n";
  Trajectory t;
  const Error e2 = plan_trajectory_from_file(avatar, lab, PlanOptions{}, &t);
  EXPECT_EQ(e2.status, Status::kParseError);
  EXPECT_NE(e2.message.find("bad.lab:2"), std::string::npos) << e2.message;
}

TEST_F(ErrorMatrixSdk, UnknownPhoneme) {
  PlanOptions o;
  o.unknown_phonemes = UnknownPhonemePolicy::kFail;
  Trajectory t;
  const Error e = plan_trajectory(avatar, {{"sil", 0.0, 0.1}, {"qqq", 0.1, 0.3}}, o, &t);
  EXPECT_EQ(e.status, Status::kUnknownPhoneme);
  EXPECT_NE(e.message.find("'qqq'"), std::string::npos) << e.message;
  // Default policy: silence and a warning.
  EXPECT_TRUE(plan_trajectory(avatar, {{"sil", 0.0, 0.1}, {"qqq", 0.1, 0.3}}, PlanOptions{}, &t).ok());
  ASSERT_EQ(t.warnings().size(), 1u);
  EXPECT_NE(t.warnings()[0].find("qqq"), std::string::npos);
}

TEST_F(ErrorMatrixSdk, OutOfRangeThroughTheCApi) {
  const std::vector<uint8_t> b = golden();
  FacetAvatar* a = nullptr;
  ASSERT_EQ(facet_avatar_load_bytes(b.data(), b.size(), &a), FACET_OK);
  FacetCamera cam;
  EXPECT_EQ(facet_avatar_capture_camera(a, 2, &cam), FACET_OUT_OF_RANGE);
  EXPECT_NE(std::string(facet_last_error_message()).find("view"), std::string::npos) << facet_last_error_message();
  float coeffs[16];
  EXPECT_EQ(facet_avatar_prototype_shape(a, 99, coeffs, avatar.shape_mode_count()), FACET_OUT_OF_RANGE);
  facet_avatar_release(a);
  FacetAvatar* none = nullptr;
  EXPECT_EQ(facet_avatar_load_bytes("xx", 2, &none), FACET_PARSE_ERROR);
  EXPECT_EQ(none, nullptr);
  EXPECT_NE(std::string(facet_last_error_message()).find("NOT_GLB"), std::string::npos) << facet_last_error_message();
}

// ------------------------------------------------------- docs/errors.md names every code

TEST(ErrorMatrixDoc, EveryCodeIsDocumented) {
  const std::string doc = text_of(FACET_ERRORS_DOC);
  ASSERT_FALSE(doc.empty()) << FACET_ERRORS_DOC;
  for (int c = 0; c <= static_cast<int>(ErrorCode::kInternal); ++c) {
    const std::string name = format::error_code_name(static_cast<ErrorCode>(c));
    EXPECT_NE(doc.find("`" + name + "`"), std::string::npos) << "format code " << name << " missing in docs/errors.md";
  }
  for (int s = 0; s <= static_cast<int>(Status::kInternal); ++s) {
    const std::string name = status_name(static_cast<Status>(s));
    EXPECT_NE(doc.find("`" + name + "`"), std::string::npos) << "SDK status " << name << " missing in docs/errors.md";
    EXPECT_NE(doc.find(std::string("`FACET_") + (s == 0 ? "OK" : name) + "`"), std::string::npos) << "C status FACET_" << name;
  }
  for (const char* code : {"FACET_VERSION_UNSUPPORTED", "FACET_VERSION_BELOW_CONTENT", "FACET_EMPTY", "FACET_COUNT_MISMATCH", "FACET_INDEX_OUT_OF_RANGE",
                           "FACET_NON_FINITE", "FACET_MODES_NOT_ORTHONORMAL", "FACET_EIGENVALUE_NOT_POSITIVE",
                           "FACET_EIGENVALUES_NOT_SORTED", "FACET_LAYOUT_INCOMPLETE", "FACET_LAYOUT_OUT_OF_BOUNDS",
                           "FACET_VARIANCE_NOT_POSITIVE", "FACET_PHONEME_TABLE_INCOMPLETE", "FACET_IMAGE_UNDECODABLE",
                           "FACET_IMAGE_SIZE_MISMATCH", "FACET_CAMERA_INVALID", "FACET_VALUE_INVALID",
                           "FACET_TEXTURE_WEIGHTS_NOT_NORMALIZED", "FACET_LANDMARK_ID_INVALID", "FACET_TRIANGLE_DEGENERATE"})
    EXPECT_NE(doc.find(std::string("`") + code + "`"), std::string::npos) << "validator code " << code;
}

}  // namespace
}  // namespace facet
