// facet::Avatar: creation from an Asset and from .glb bytes, refusal of invalid assets, queries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "facet/format/gltf_io.h"
#include "facet/format/image_codec.h"
#include "sdk_test_support.h"

namespace {

using facet_test::small_asset;
using facet_test::small_avatar;

TEST(Avatar, CountsMatchTheAsset) {
  const facet::Avatar& a = small_avatar();
  const auto& asset = small_asset();
  ASSERT_TRUE(a.loaded());
  EXPECT_EQ(a.shape_mode_count(), asset.shape.mode_count);
  EXPECT_EQ(a.prototype_count(), asset.prototype_count);
  EXPECT_EQ(a.parameter_count(), asset.shape.mode_count + asset.prototype_count);
  EXPECT_EQ(a.vertex_count(), asset.shape.vertex_count);
  EXPECT_EQ(a.triangle_count() * 3, asset.shape.triangles.size());
  EXPECT_EQ(a.rigid_vertex_count() * 3, asset.rigid.positions.size());
  EXPECT_EQ(a.phoneme_class_count(), asset.phonemes.class_names.size());
  EXPECT_FLOAT_EQ(a.frame_rate_hz(), asset.frame_rate_hz);
  EXPECT_GT(a.workspace_bytes(), 0u);
  // The block holds at least all decoded prototypes of both views.
  const size_t proto_bytes = 2ull * asset.prototype_count * asset.views[0].width_px * asset.views[0].height_px * 3;
  EXPECT_GE(a.memory_bytes(), proto_bytes);
}

TEST(Avatar, ScaledModesAreModesTimesSqrtEigenvalue) {
  const facet::Avatar& a = small_avatar();
  const auto& s = small_asset().shape;
  const auto m = a.scaled_modes();
  ASSERT_EQ(m.size, s.modes.size());
  for (size_t k = 0; k < s.mode_count; ++k)
    for (size_t j = 0; j < 3 * size_t{s.vertex_count}; j += 7)
      EXPECT_NEAR(m[k * 3 * s.vertex_count + j], s.modes[k * 3 * s.vertex_count + j] * std::sqrt(s.eigenvalues[k]), 1e-7);
}

TEST(Avatar, DecodedImagesMatchTheCodec) {
  const facet::Avatar& a = small_avatar();
  const auto& asset = small_asset();
  for (uint32_t v = 0; v < 2; ++v) {
    std::vector<uint8_t> px;
    ASSERT_TRUE(facet::format::decode_image(asset.views[v].prototypes[2], &px).ok());
    const facet::ImageView img = a.prototype_image(v, 2);
    ASSERT_EQ(px.size(), size_t{img.width_px} * img.height_px * 3);
    EXPECT_EQ(0, std::memcmp(px.data(), img.pixels, px.size()));
  }
  EXPECT_EQ(a.prototype_image(0, a.prototype_count()).pixels, nullptr);
  EXPECT_EQ(a.prototype_image(2, 0).pixels, nullptr);
}

TEST(Avatar, LoadsFromGlbBytesAndFile) {
  std::vector<uint8_t> glb;
  ASSERT_TRUE(facet::format::write_glb(small_asset(), &glb).ok());
  facet::Avatar a;
  facet::Error e = facet::Avatar::load_bytes(glb.data(), glb.size(), &a);
  ASSERT_TRUE(e.ok()) << e.message;
  EXPECT_EQ(a.prototype_count(), small_avatar().prototype_count());
  EXPECT_EQ(0, std::memcmp(a.prototype_image(1, 3).pixels, small_avatar().prototype_image(1, 3).pixels,
                           size_t{a.layout(1).width_px} * a.layout(1).height_px * 3));

  const std::string path = ::testing::TempDir() + "facet_sdk_avatar_test.glb";
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fwrite(glb.data(), 1, glb.size(), f);
  std::fclose(f);
  facet::Avatar b;
  e = facet::Avatar::load_file(path, &b);
  EXPECT_TRUE(e.ok()) << e.message;
  EXPECT_EQ(b.vertex_count(), a.vertex_count());
  std::remove(path.c_str());
}

TEST(Avatar, RefusesBadInputWithTheRightStatus) {
  facet::Avatar a;
  const uint8_t garbage[64] = {1, 2, 3};
  facet::Error e = facet::Avatar::load_bytes(garbage, sizeof garbage, &a);
  EXPECT_EQ(e.status, facet::Status::kParseError);
  EXPECT_FALSE(e.message.empty());
  EXPECT_FALSE(a.loaded());
  e = facet::Avatar::load_file("/nonexistent/dir/none.glb", &a);
  EXPECT_EQ(e.status, facet::Status::kIoError);
  // Not regular files: a directory (reading it used to throw out of the API) and a device that
  // never ends (reading it used to grow without bound). Both are refused before a byte is read.
  e = facet::Avatar::load_file(::testing::TempDir(), &a);
  EXPECT_EQ(e.status, facet::Status::kIoError);
  EXPECT_NE(e.message.find("not a regular file"), std::string::npos) << e.message;
  e = facet::Avatar::load_file("/dev/zero", &a);
  EXPECT_EQ(e.status, facet::Status::kIoError);
  EXPECT_NE(e.message.find("/dev/zero: "), std::string::npos) << e.message;
  EXPECT_FALSE(a.loaded());
  // Truncated glb.
  std::vector<uint8_t> glb;
  ASSERT_TRUE(facet::format::write_glb(small_asset(), &glb).ok());
  e = facet::Avatar::load_bytes(glb.data(), glb.size() / 2, &a);
  EXPECT_EQ(e.status, facet::Status::kParseError);
}

TEST(Avatar, RefusesAnInvalidAssetWithTheValidatorsMessage) {
  facet::format::Asset bad = small_asset();
  bad.shape.eigenvalues[0] = bad.shape.eigenvalues[1] * 0.5f;  // no longer sorted
  facet::Avatar a;
  facet::Error e = facet::Avatar::create(bad, &a);
  EXPECT_EQ(e.status, facet::Status::kInvalidAsset);
  EXPECT_NE(e.message.find("FACET_EIGENVALUES_NOT_SORTED"), std::string::npos) << e.message;
  EXPECT_FALSE(a.loaded());

  facet::format::Asset broken = small_asset();
  broken.views[0].prototypes.pop_back();
  e = facet::Avatar::create(broken, &a);
  EXPECT_EQ(e.status, facet::Status::kInvalidAsset);
}

// The loader decodes the images itself (in parallel) and reports a bad one the way the validator
// would: its code and JSON pointer.
TEST(Avatar, RefusesABrokenImageWithTheValidatorsCodeAndPointer) {
  facet::format::Asset bad = small_asset();
  auto& enc = bad.views[1].prototypes[2].encoded;
  enc.resize(enc.size() / 2);   // truncated PNG
  facet::Avatar a;
  facet::Error e = facet::Avatar::create(bad, &a);
  EXPECT_EQ(e.status, facet::Status::kInvalidAsset);
  EXPECT_NE(e.message.find("FACET_IMAGE_UNDECODABLE"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("/extensions/FACET_talking_head/views/1/prototypes/2"), std::string::npos) << e.message;
  EXPECT_FALSE(a.loaded());

  // An image that decodes, but to another size than declared.
  facet::format::Asset other = small_asset();
  const facet::format::Image& mask = other.views[0].mask;
  std::vector<uint8_t> px(size_t{mask.width_px - 1} * mask.height_px, 200);
  ASSERT_TRUE(facet::format::encode_png(px.data(), mask.width_px - 1, mask.height_px, 1, &other.views[0].mask.encoded).ok());
  e = facet::Avatar::create(other, &a);
  EXPECT_EQ(e.status, facet::Status::kInvalidAsset);
  EXPECT_NE(e.message.find("FACET_IMAGE_SIZE_MISMATCH"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("/views/0/mask"), std::string::npos) << e.message;
}

TEST(Avatar, IsMovable) {
  facet::Avatar a;
  ASSERT_TRUE(facet::Avatar::create(small_asset(), &a).ok());
  const size_t bytes = a.memory_bytes();
  facet::Avatar b(std::move(a));
  EXPECT_FALSE(a.loaded());  // NOLINT: moved-from state is documented as empty
  EXPECT_TRUE(b.loaded());
  EXPECT_EQ(b.memory_bytes(), bytes);
  facet::Avatar c;
  c = std::move(b);
  EXPECT_TRUE(c.loaded());
  EXPECT_EQ(a.prototype_count(), 0u);
}

TEST(Avatar, PhonemeLookup) {
  const facet::Avatar& a = small_avatar();
  EXPECT_EQ(a.phoneme_class("m"), 4);
  EXPECT_EQ(a.phoneme_class("i:"), 2);
  EXPECT_EQ(a.phoneme_class("M"), 4);     // case folded
  EXPECT_EQ(a.phoneme_class("'a"), 1);    // stress mark dropped
  EXPECT_EQ(a.phoneme_class("zz"), -1);
  EXPECT_EQ(a.phoneme_class(nullptr), -1);
  EXPECT_STREQ(a.phoneme_class_name(0), "sil");
  EXPECT_STREQ(a.phoneme_class_name(99), "");
  EXPECT_EQ(a.class_mean(1).size, a.parameter_count());
}

// Symbols that differ only in case are different espeak-ng phonemes ("E" and "e", "A" and "a"):
// the stress-stripped key keeps the case before it is folded, and equal folded keys resolve to
// the entry first in the inventory, whatever the sort or the search does with them.
TEST(Avatar, PhonemeLookupKeepsCaseBeforeFoldingIt) {
  facet::format::Asset asset = small_asset();
  auto& inv = asset.phonemes.inventory;
  const uint32_t C = static_cast<uint32_t>(asset.phonemes.class_names.size());
  ASSERT_GE(C, 4u);
  inv.clear();
  inv = {{"sil", 0}, {"E", 1}, {"e", 2}, {"OW", 3}, {"ow", 1}, {"A", 2}, {"a", 3}};
  for (uint32_t c = 4; c < C; ++c) inv.push_back({"x" + std::to_string(c), c});
  facet::Avatar a;
  const facet::Error err = facet::Avatar::create(asset, &a);
  ASSERT_TRUE(err.ok()) << err.message;
  EXPECT_EQ(a.phoneme_class("E"), 1);
  EXPECT_EQ(a.phoneme_class("e"), 2);
  EXPECT_EQ(a.phoneme_class("E1"), 1);     // stress dropped, case kept: "E", not "e"
  EXPECT_EQ(a.phoneme_class("'e"), 2);
  EXPECT_EQ(a.phoneme_class("A2"), 2);
  EXPECT_EQ(a.phoneme_class("a,"), 3);
  EXPECT_EQ(a.phoneme_class("OW1"), 3);
  EXPECT_EQ(a.phoneme_class("ow0"), 1);
  EXPECT_EQ(a.phoneme_class("Ow1"), 3);    // folded: "OW" and "ow" both match; "OW" comes first
  EXPECT_EQ(a.phoneme_class("oW"), 3);
  EXPECT_EQ(a.phoneme_class("\xCB\x88" "E"), 1);   // U+02C8 before the vowel
  EXPECT_EQ(a.phoneme_class("1"), -1);     // nothing left after the stress digits
  EXPECT_EQ(a.phoneme_class("Q"), -1);
}

}  // namespace
