// add_morph_weight_animation (facet/format/animation.h): appends a glTF animation of the face
// node's morph weights, with the texture weights in the animation's FACET_talking_head extension.
// The container is split with the library's own GLB parser, the JSON edited as a document, and
// the new keyframe data appended to the BIN chunk, so nothing already in the file is rewritten.
#include "facet/format/animation.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "facet/format/asset.h"
#include "glb_container.h"
#include "gltf_schema.h"

namespace facet::format {
namespace {

using nlohmann::json;
using namespace detail;

Error check_animation(const MorphAnimation& a) {
  const size_t F = a.times_s.size();
  if (F == 0) return Error::make(ErrorCode::kCountMismatch, "the animation has no keyframes");
  if (a.morph_target_count == 0) return Error::make(ErrorCode::kCountMismatch, "morph_target_count is 0");
  if (a.morph_weights.size() != F * a.morph_target_count)
    return Error::make(ErrorCode::kCountMismatch,
                       "morph_weights has " + std::to_string(a.morph_weights.size()) + " values, expected " +
                           std::to_string(F * a.morph_target_count));
  if (a.texture_weights.size() != F * a.texture_weight_count)
    return Error::make(ErrorCode::kCountMismatch,
                       "texture_weights has " + std::to_string(a.texture_weights.size()) + " values, expected " +
                           std::to_string(F * a.texture_weight_count));
  if (a.interpolation != "LINEAR" && a.interpolation != "STEP")
    return Error::make(ErrorCode::kInvalidValue, "interpolation must be LINEAR or STEP, got '" + a.interpolation + "'");
  for (size_t i = 0; i < F; ++i) {
    if (!std::isfinite(a.times_s[i]) || a.times_s[i] < 0.0f)
      return Error::make(ErrorCode::kInvalidValue, "keyframe time " + std::to_string(i) + " is negative or not finite");
    if (i > 0 && !(a.times_s[i] > a.times_s[i - 1]))
      return Error::make(ErrorCode::kInvalidValue, "keyframe times must increase strictly (index " + std::to_string(i) + ")");
  }
  for (const std::vector<float>* v : {&a.morph_weights, &a.texture_weights})
    for (float x : *v)
      if (!std::isfinite(x)) return Error::make(ErrorCode::kNonFinite, "animation weights hold NaN or infinity");
  return {};
}

// Appends `count` floats as a new buffer view + accessor; returns the accessor index.
int append_floats(json* doc, std::vector<uint8_t>* bin, const float* v, size_t count, bool min_max) {
  bin->resize((bin->size() + 3) & ~size_t{3}, 0);
  const size_t offset = bin->size();
  const size_t bytes = count * sizeof(float);
  bin->resize(offset + bytes);
  std::memcpy(bin->data() + offset, v, bytes);
  json& views = (*doc)["bufferViews"];
  views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
  json acc = {{"bufferView", views.size() - 1}, {"componentType", kFloat}, {"count", count}, {"type", "SCALAR"}};
  if (min_max) {
    const auto mm = std::minmax_element(v, v + count);
    acc["min"] = json::array({static_cast<double>(*mm.first)});
    acc["max"] = json::array({static_cast<double>(*mm.second)});
  }
  json& accessors = (*doc)["accessors"];
  accessors.push_back(std::move(acc));
  return static_cast<int>(accessors.size() - 1);
}

}  // namespace

Error add_morph_weight_animation(const std::vector<uint8_t>& glb_in, const MorphAnimation& anim,
                                 std::vector<uint8_t>* glb_out) {
  if (glb_out == nullptr) return Error::make(ErrorCode::kInvalidArgument, "glb_out is null");
  glb_out->clear();
  Error err = check_animation(anim);
  if (!err.ok()) return err;
  GlbChunks chunks;
  err = parse_glb(glb_in.data(), glb_in.size(), &chunks);
  if (!err.ok()) return err;
  json doc = json::parse(chunks.json, chunks.json + chunks.json_size, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return Error::make(ErrorCode::kJsonParse, "the JSON chunk does not parse");
  const json* ext = nullptr;
  if (doc.contains("extensions") && doc["extensions"].is_object() && doc["extensions"].contains(kExtensionName))
    ext = &doc["extensions"][kExtensionName];
  if (ext == nullptr || !ext->is_object())
    return Error::make(ErrorCode::kNotFacetAsset, "no FACET_talking_head root extension", "/extensions");
  if (!ext->contains("node") || !(*ext)["node"].is_number_unsigned())
    return Error::make(ErrorCode::kMissingProperty, "the extension names no face node", std::string(kExtPointer) + "/node");
  const size_t node = (*ext)["node"].get<size_t>();
  if (!doc.contains("nodes") || !doc["nodes"].is_array() || node >= doc["nodes"].size())
    return Error::make(ErrorCode::kIndexOutOfRange, "face node index out of range", std::string(kExtPointer) + "/node");
  const json& face = doc["nodes"][node];
  if (!face.contains("mesh") || !face["mesh"].is_number_unsigned() || !doc.contains("meshes") ||
      face["mesh"].get<size_t>() >= doc["meshes"].size())
    return Error::make(ErrorCode::kIndexOutOfRange, "the face node has no valid mesh", "/nodes/" + std::to_string(node));
  const json& mesh = doc["meshes"][face["mesh"].get<size_t>()];
  size_t targets = 0;
  if (mesh.contains("primitives") && mesh["primitives"].is_array() && !mesh["primitives"].empty() &&
      mesh["primitives"][0].contains("targets") && mesh["primitives"][0]["targets"].is_array())
    targets = mesh["primitives"][0]["targets"].size();
  if (targets != anim.morph_target_count)
    return Error::make(ErrorCode::kCountMismatch,
                       "the face mesh has " + std::to_string(targets) + " morph targets, the animation " +
                           std::to_string(anim.morph_target_count));

  std::vector<uint8_t> bin;
  if (chunks.bin != nullptr) bin.assign(chunks.bin, chunks.bin + chunks.bin_size);
  if (!doc.contains("buffers") || !doc["buffers"].is_array() || doc["buffers"].empty()) {
    doc["buffers"] = json::array({json::object()});
  }
  if (doc["buffers"][0].contains("uri"))
    return Error::make(ErrorCode::kInvalidValue, "buffer 0 is external; the GLB BIN chunk is needed", "/buffers/0");
  if (!doc.contains("bufferViews")) doc["bufferViews"] = json::array();
  if (!doc.contains("accessors")) doc["accessors"] = json::array();

  const int input = append_floats(&doc, &bin, anim.times_s.data(), anim.times_s.size(), true);
  const int output = append_floats(&doc, &bin, anim.morph_weights.data(), anim.morph_weights.size(), false);
  json a = {{"name", anim.name},
            {"samplers", json::array({{{"input", input}, {"output", output}, {"interpolation", anim.interpolation}}})},
            {"channels", json::array({{{"sampler", 0}, {"target", {{"node", node}, {"path", "weights"}}}}})}};
  if (anim.texture_weight_count > 0) {
    const int tex = append_floats(&doc, &bin, anim.texture_weights.data(), anim.texture_weights.size(), false);
    a["extensions"] = {{kExtensionName, {{"textureWeights", tex}, {"prototypeCount", anim.texture_weight_count}}}};
  }
  if (!doc.contains("animations") || !doc["animations"].is_array()) doc["animations"] = json::array();
  doc["animations"].push_back(std::move(a));
  bin.resize((bin.size() + 3) & ~size_t{3}, 0);
  if (bin.size() > kMaxGlbBytes) return Error::make(ErrorCode::kLimitExceeded, "the result is beyond the 1 GiB GLB limit");
  doc["buffers"][0]["byteLength"] = bin.size();
  assemble_glb(doc.dump(), bin, glb_out);
  return {};
}

}  // namespace facet::format
