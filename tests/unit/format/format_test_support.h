// Helpers shared by the format unit tests: exact Asset comparison and editing of a .glb's JSON
// or binary chunk (to build bad inputs from a good file).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facet/format/asset.h"

namespace facet::format::testing {

inline bool same_floats(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

inline void expect_same_image(const Image& a, const Image& b, const std::string& what) {
  EXPECT_EQ(a.name, b.name) << what;
  EXPECT_EQ(a.mime_type, b.mime_type) << what;
  EXPECT_EQ(a.width_px, b.width_px) << what;
  EXPECT_EQ(a.height_px, b.height_px) << what;
  EXPECT_EQ(a.channels, b.channels) << what;
  EXPECT_EQ(a.encoded, b.encoded) << what;
}

// Every field, floats bit-exact.
inline void expect_same_asset(const Asset& a, const Asset& b) {
  EXPECT_EQ(a.version_major, b.version_major);
  EXPECT_EQ(a.version_minor, b.version_minor);
  EXPECT_EQ(a.subject.name, b.subject.name);
  EXPECT_EQ(a.subject.language, b.subject.language);
  EXPECT_EQ(a.subject.landmark_markup, b.subject.landmark_markup);
  EXPECT_EQ(a.subject.generator, b.subject.generator);
  EXPECT_EQ(a.frame_rate_hz, b.frame_rate_hz);
  EXPECT_EQ(a.prototype_count, b.prototype_count);
  EXPECT_EQ(a.shape.vertex_count, b.shape.vertex_count);
  EXPECT_EQ(a.shape.mode_count, b.shape.mode_count);
  EXPECT_TRUE(same_floats(a.shape.mean, b.shape.mean));
  EXPECT_TRUE(same_floats(a.shape.modes, b.shape.modes));
  EXPECT_TRUE(same_floats(a.shape.eigenvalues, b.shape.eigenvalues));
  EXPECT_EQ(a.shape.triangles, b.shape.triangles);
  EXPECT_EQ(a.shape.landmark_ids, b.shape.landmark_ids);
  EXPECT_TRUE(same_floats(a.rigid.positions, b.rigid.positions));
  EXPECT_EQ(a.rigid.triangles, b.rigid.triangles);
  EXPECT_TRUE(same_floats(a.rigid.uv0, b.rigid.uv0));
  EXPECT_TRUE(same_floats(a.rigid.uv1, b.rigid.uv1));
  EXPECT_EQ(a.rigid.landmark_ids, b.rigid.landmark_ids);
  for (size_t i = 0; i < 2; ++i) {
    const Camera &p = a.cameras[i], &q = b.cameras[i];
    EXPECT_EQ(p.name, q.name);
    EXPECT_EQ(p.image_width_px, q.image_width_px);
    EXPECT_EQ(p.image_height_px, q.image_height_px);
    EXPECT_EQ(p.fx_px, q.fx_px);
    EXPECT_EQ(p.fy_px, q.fy_px);
    EXPECT_EQ(p.cx_px, q.cx_px);
    EXPECT_EQ(p.cy_px, q.cy_px);
    EXPECT_EQ(p.distortion, q.distortion);
    EXPECT_EQ(p.R, q.R);
    EXPECT_EQ(p.t, q.t);
    const ViewLayout &v = a.views[i], &w = b.views[i];
    EXPECT_EQ(v.width_px, w.width_px);
    EXPECT_EQ(v.height_px, w.height_px);
    EXPECT_EQ(v.origin_px, w.origin_px);
    EXPECT_EQ(v.scale, w.scale);
    EXPECT_TRUE(same_floats(v.vertices_px, w.vertices_px));
    EXPECT_EQ(v.triangles, w.triangles);
    expect_same_image(v.mask, w.mask, "mask");
    expect_same_image(v.reference_frame, w.reference_frame, "reference frame");
    expect_same_image(v.background_frame, w.background_frame, "background frame");
    ASSERT_EQ(v.prototypes.size(), w.prototypes.size());
    for (size_t p2 = 0; p2 < v.prototypes.size(); ++p2) expect_same_image(v.prototypes[p2], w.prototypes[p2], "prototype");
  }
  EXPECT_TRUE(same_floats(a.prototype_shape_coefficients, b.prototype_shape_coefficients));
  EXPECT_EQ(a.prototype_frame_ids, b.prototype_frame_ids);
  EXPECT_EQ(a.reference_prototype, b.reference_prototype);
  EXPECT_EQ(a.phonemes.class_names, b.phonemes.class_names);
  EXPECT_EQ(a.phonemes.silence_class, b.phonemes.silence_class);
  EXPECT_EQ(a.phonemes.inventory, b.phonemes.inventory);
  EXPECT_EQ(a.phonemes.parameter_count, b.phonemes.parameter_count);
  EXPECT_TRUE(same_floats(a.phonemes.means, b.phonemes.means));
  EXPECT_TRUE(same_floats(a.phonemes.variances, b.phonemes.variances));
  EXPECT_EQ(a.phonemes.smoothness, b.phonemes.smoothness);
  EXPECT_EQ(a.phonemes.smoothness_order, b.phonemes.smoothness_order);
  EXPECT_TRUE(same_floats(a.phonemes.smoothness_weights, b.phonemes.smoothness_weights));
  EXPECT_TRUE(same_floats(a.phonemes.shape_covariances, b.phonemes.shape_covariances));
  EXPECT_EQ(a.draco_rigid, b.draco_rigid);
  EXPECT_EQ(a.other_extensions_json, b.other_extensions_json);
}

inline uint32_t get_u32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t{b[at]} | (uint32_t{b[at + 1]} << 8) | (uint32_t{b[at + 2]} << 16) | (uint32_t{b[at + 3]} << 24);
}
inline void put_u32(std::vector<uint8_t>* b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) (*b)[at + static_cast<size_t>(i)] = static_cast<uint8_t>((v >> (8 * i)) & 0xFF);
}

// A .glb split into its JSON document and BIN chunk, and put back together.
struct GlbParts {
  nlohmann::json json;
  std::vector<uint8_t> bin;

  static GlbParts split(const std::vector<uint8_t>& glb) {
    GlbParts p;
    const uint32_t json_len = get_u32(glb, 12);
    p.json = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + json_len);
    const size_t bin_at = 20 + json_len;
    if (bin_at + 8 <= glb.size()) {
      const uint32_t bin_len = get_u32(glb, bin_at);
      p.bin.assign(glb.begin() + static_cast<std::ptrdiff_t>(bin_at + 8), glb.begin() + static_cast<std::ptrdiff_t>(bin_at + 8 + bin_len));
    }
    return p;
  }

  std::vector<uint8_t> join() const { return join_text(json.dump()); }

  std::vector<uint8_t> join_text(std::string text) const {
    while (text.size() % 4) text.push_back(' ');
    std::vector<uint8_t> out(12, 0);
    put_u32(&out, 0, 0x46546C67);
    put_u32(&out, 4, 2);
    std::vector<uint8_t> chunk(8, 0);
    put_u32(&chunk, 0, static_cast<uint32_t>(text.size()));
    put_u32(&chunk, 4, 0x4E4F534A);
    out.insert(out.end(), chunk.begin(), chunk.end());
    out.insert(out.end(), text.begin(), text.end());
    if (!bin.empty()) {
      put_u32(&chunk, 0, static_cast<uint32_t>(bin.size()));
      put_u32(&chunk, 4, 0x004E4942);
      out.insert(out.end(), chunk.begin(), chunk.end());
      out.insert(out.end(), bin.begin(), bin.end());
    }
    put_u32(&out, 8, static_cast<uint32_t>(out.size()));
    return out;
  }

  nlohmann::json& ext() { return json["extensions"]["FACET_talking_head"]; }

  // Byte offset in `bin` of element 0 of accessor `index`.
  size_t accessor_offset(size_t index) const {
    const auto& a = json["accessors"][index];
    const auto& v = json["bufferViews"][a["bufferView"].get<size_t>()];
    return v.value("byteOffset", size_t{0}) + a.value("byteOffset", size_t{0});
  }
};

}  // namespace facet::format::testing
