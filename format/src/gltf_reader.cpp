// read_glb: parses an untrusted .glb into an Asset.
//
// Order of checks (each failure is a named error with a JSON pointer, never a crash):
//  1. GLB container (magic, version, lengths, chunks)               -> glb_container.cpp
//  2. JSON: nesting depth, syntax, a glTF 2.0 document, our extension and its version
//  3. every index and byte range tinygltf would follow without checking (buffers, views,
//     accessors, images, meshes, Draco streams)                        -> check_structure()
//  4. tinygltf parses the document and decodes Draco                  -> tinygltf_draco.cpp
//  5. the extension's members and every accessor it names: type, count, range, finite values
//     -> read_extension(); counts are compared with the extension's declarations before any
//     vector is sized, and every accessor's bytes must lie inside its buffer view.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "draco_rigid.h"
#include "facet/format/gltf_io.h"
#include "facet/format/image_codec.h"
#include "glb_container.h"
#include "gltf_schema.h"
#include "json_fields.h"
#include "tinygltf_draco.h"

namespace facet::format {
namespace {

using namespace detail;

constexpr size_t kMaxJsonDepth = 64;
const std::string kExt = kExtPointer;

std::string idx_ptr(const char* array, size_t i) { return std::string("/") + array + "/" + std::to_string(i); }

#define FACET_TRY(expr)            \
  do {                             \
    Error facet_err_ = (expr);     \
    if (!facet_err_.ok()) return facet_err_; \
  } while (0)

int component_size(uint64_t ct) {
  switch (ct) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
  }
}

int type_components(const std::string& t) {
  if (t == "SCALAR") return 1;
  if (t == "VEC2") return 2;
  if (t == "VEC3") return 3;
  if (t == "VEC4") return 4;
  if (t == "MAT2") return 4;
  if (t == "MAT3") return 9;
  if (t == "MAT4") return 16;
  return 0;
}

// Checks an index member against the size of the array it points into.
Error check_index(const Json& obj, const char* key, const std::string& ptr, size_t bound, bool required, uint64_t* out = nullptr) {
  uint64_t v = 0;
  if (bound == 0 && member(obj, key) != nullptr)
    return Error::make(ErrorCode::kIndexOutOfRange, std::string("'") + key + "' points into an empty array", ptr + "/" + key);
  FACET_TRY(get_uint(obj, key, ptr, bound == 0 ? 0 : bound - 1, &v, required, 0, ErrorCode::kIndexOutOfRange));
  if (out) *out = member(obj, key) ? v : std::numeric_limits<uint64_t>::max();
  return {};
}

size_t array_size(const Json& doc, const char* key) {
  const Json* a = member(doc, key);
  return a != nullptr && a->is_array() ? a->size() : 0;
}

// Step 3: what tinygltf follows without checking, and what a Facet asset may not use.
Error check_structure(const Json& doc, size_t bin_size, const uint8_t* bin) {
  for (const char* key : {"buffers", "bufferViews", "accessors", "images", "textures", "samplers", "materials", "meshes",
                          "nodes", "scenes", "cameras", "skins", "animations"}) {
    const Json* a = member(doc, key);
    if (a != nullptr && !a->is_array()) return Error::make(ErrorCode::kNotGltf, "must be an array", std::string("/") + key);
    if (a != nullptr)
      for (size_t i = 0; i < a->size(); ++i)
        if (!(*a)[i].is_object()) return Error::make(ErrorCode::kNotGltf, "must be an object", idx_ptr(key, i));
  }
  const size_t n_buffers = array_size(doc, "buffers"), n_views = array_size(doc, "bufferViews"),
               n_acc = array_size(doc, "accessors"), n_images = array_size(doc, "images"),
               n_tex = array_size(doc, "textures"), n_samplers = array_size(doc, "samplers"),
               n_mat = array_size(doc, "materials"), n_meshes = array_size(doc, "meshes"),
               n_nodes = array_size(doc, "nodes"), n_cams = array_size(doc, "cameras"), n_skins = array_size(doc, "skins");
  if (n_buffers > 1) return Error::make(ErrorCode::kInvalidValue, "a Facet asset has exactly one buffer (the GLB BIN chunk)", "/buffers");
  uint64_t buffer_len = 0;
  if (n_buffers == 1) {
    const Json& b = doc["buffers"][0];
    if (member(b, "uri") != nullptr)
      return Error::make(ErrorCode::kInvalidValue, "external or data-URI buffers are not allowed in a Facet asset", "/buffers/0/uri");
    FACET_TRY(get_uint(b, "byteLength", "/buffers/0", kMaxGlbBytes, &buffer_len, true, 0, ErrorCode::kLimitExceeded));
    if (buffer_len > bin_size || bin == nullptr)
      return Error::make(ErrorCode::kTruncated, "buffer declares " + std::to_string(buffer_len) + " bytes, the BIN chunk has " +
                                                    std::to_string(bin_size), "/buffers/0/byteLength");
  }
  std::vector<uint64_t> view_off(n_views), view_len(n_views), view_stride(n_views);
  for (size_t i = 0; i < n_views; ++i) {
    const Json& v = doc["bufferViews"][i];
    const std::string p = idx_ptr("bufferViews", i);
    FACET_TRY(check_index(v, "buffer", p, n_buffers, true));
    FACET_TRY(get_uint(v, "byteOffset", p, kMaxGlbBytes, &view_off[i], false, 0, ErrorCode::kIndexOutOfRange));
    FACET_TRY(get_uint(v, "byteLength", p, kMaxGlbBytes, &view_len[i], true, 0, ErrorCode::kLimitExceeded));
    FACET_TRY(get_uint(v, "byteStride", p, 252, &view_stride[i], false, 0, ErrorCode::kInvalidValue));
    if (view_stride[i] != 0 && (view_stride[i] < 4 || view_stride[i] % 4 != 0))
      return Error::make(ErrorCode::kInvalidValue, "byteStride must be a multiple of 4 in [4, 252]", p + "/byteStride");
    if (view_off[i] + view_len[i] > buffer_len)
      return Error::make(ErrorCode::kIndexOutOfRange, "bytes [" + std::to_string(view_off[i]) + ", " + std::to_string(view_off[i] + view_len[i]) +
                                                          ") lie outside the buffer of " + std::to_string(buffer_len) + " bytes", p);
  }
  std::vector<uint64_t> acc_count(n_acc), acc_ct(n_acc);
  std::vector<int> acc_comps(n_acc);
  for (size_t i = 0; i < n_acc; ++i) {
    const Json& a = doc["accessors"][i];
    const std::string p = idx_ptr("accessors", i);
    if (member(a, "sparse") != nullptr) return Error::make(ErrorCode::kInvalidValue, "sparse accessors are not used by Facet assets", p + "/sparse");
    uint64_t view = 0, offset = 0;
    FACET_TRY(check_index(a, "bufferView", p, n_views, false, &view));
    FACET_TRY(get_uint(a, "byteOffset", p, kMaxGlbBytes, &offset, false, 0, ErrorCode::kIndexOutOfRange));
    FACET_TRY(get_uint(a, "componentType", p, 5126, &acc_ct[i], true, 0, ErrorCode::kInvalidValue));
    const int cs = component_size(acc_ct[i]);
    if (cs == 0) return Error::make(ErrorCode::kInvalidValue, "unknown componentType " + std::to_string(acc_ct[i]), p + "/componentType");
    std::string type;
    FACET_TRY(get_string(a, "type", p, &type));
    acc_comps[i] = type_components(type);
    if (acc_comps[i] == 0) return Error::make(ErrorCode::kInvalidValue, "unknown accessor type '" + type + "'", p + "/type");
    FACET_TRY(get_uint(a, "count", p, kMaxGlbBytes, &acc_count[i], true, 0, ErrorCode::kLimitExceeded));
    if (acc_count[i] == 0) return Error::make(ErrorCode::kInvalidValue, "count must be >= 1", p + "/count");
    if (member(a, "bufferView") != nullptr) {
      const uint64_t elem = static_cast<uint64_t>(cs) * static_cast<uint64_t>(acc_comps[i]);
      const uint64_t stride = view_stride[view] != 0 ? view_stride[view] : elem;
      const uint64_t need = offset + stride * (acc_count[i] - 1) + elem;  // all terms < 2^31, no overflow
      if (need > view_len[view])
        return Error::make(ErrorCode::kIndexOutOfRange, "accessor needs " + std::to_string(need) + " bytes, bufferView " +
                                                            std::to_string(view) + " has " + std::to_string(view_len[view]), p + "/count");
      if (offset % static_cast<uint64_t>(cs) != 0 || (view_off[view] + offset) % static_cast<uint64_t>(cs) != 0)
        return Error::make(ErrorCode::kInvalidValue, "accessor data is not aligned to its component size", p + "/byteOffset");
    }
  }
  for (size_t i = 0; i < n_images; ++i) {
    const Json& im = doc["images"][i];
    const std::string p = idx_ptr("images", i);
    if (member(im, "uri") != nullptr) return Error::make(ErrorCode::kInvalidValue, "images of a Facet asset live in buffer views, not URIs", p + "/uri");
    FACET_TRY(check_index(im, "bufferView", p, n_views, true));
  }
  for (size_t i = 0; i < n_tex; ++i) {
    const std::string p = idx_ptr("textures", i);
    FACET_TRY(check_index(doc["textures"][i], "source", p, n_images, false));
    FACET_TRY(check_index(doc["textures"][i], "sampler", p, n_samplers, false));
  }
  for (size_t i = 0; i < n_mat; ++i) {
    const Json* pbr = member(doc["materials"][i], "pbrMetallicRoughness");
    if (pbr == nullptr) continue;
    for (const char* t : {"baseColorTexture", "metallicRoughnessTexture"}) {
      const Json* tex = member(*pbr, t);
      if (tex != nullptr) FACET_TRY(check_index(*tex, "index", idx_ptr("materials", i) + "/pbrMetallicRoughness/" + t, n_tex, true));
    }
  }
  for (size_t i = 0; i < n_meshes; ++i) {
    const std::string mp = idx_ptr("meshes", i);
    const Json* prims = nullptr;
    FACET_TRY(get_array(doc["meshes"][i], "primitives", mp, &prims));
    for (size_t j = 0; j < prims->size(); ++j) {
      const Json& pr = (*prims)[j];
      const std::string p = mp + "/primitives/" + std::to_string(j);
      if (!pr.is_object()) return Error::make(ErrorCode::kNotGltf, "must be an object", p);
      const Json* attrs = nullptr;
      FACET_TRY(get_object(pr, "attributes", p, &attrs));
      for (auto it = attrs->begin(); it != attrs->end(); ++it)
        FACET_TRY(check_index(*attrs, it.key().c_str(), p + "/attributes", n_acc, true));
      uint64_t indices = 0;
      FACET_TRY(check_index(pr, "indices", p, n_acc, false, &indices));
      FACET_TRY(check_index(pr, "material", p, n_mat, false));
      const Json* targets = nullptr;
      FACET_TRY(get_array(pr, "targets", p, &targets, false));
      for (size_t t = 0; t < targets->size(); ++t) {
        const Json& tg = (*targets)[t];
        if (!tg.is_object()) return Error::make(ErrorCode::kNotGltf, "morph target must be an object", p + "/targets/" + std::to_string(t));
        for (auto it = tg.begin(); it != tg.end(); ++it)
          FACET_TRY(check_index(tg, it.key().c_str(), p + "/targets/" + std::to_string(t), n_acc, true));
      }
      const Json* exts = member(pr, "extensions");
      const Json* draco = exts ? member(*exts, kDracoExtension) : nullptr;
      if (draco == nullptr) continue;
      const std::string dp = p + "/extensions/" + kDracoExtension;
      uint64_t view = 0;
      FACET_TRY(check_index(*draco, "bufferView", dp, n_views, true, &view));
      const Json* dattrs = nullptr;
      FACET_TRY(get_object(*draco, "attributes", dp, &dattrs));
      std::vector<std::pair<int, int>> ids;
      uint64_t points = 0;
      for (auto it = dattrs->begin(); it != dattrs->end(); ++it) {
        uint64_t id = 0;
        FACET_TRY(get_uint(*dattrs, it.key().c_str(), dp + "/attributes", 1u << 20, &id, true, 0, ErrorCode::kInvalidValue));
        const Json* acc = member(*attrs, it.key().c_str());
        if (acc == nullptr) return Error::make(ErrorCode::kInvalidValue, "Draco attribute '" + it.key() + "' is not a primitive attribute", dp + "/attributes");
        const size_t ai = acc->get<size_t>();
        if (acc_comps[ai] > 4) return Error::make(ErrorCode::kInvalidValue, "Draco attribute with more than 4 components", dp);
        if (points != 0 && points != acc_count[ai]) return Error::make(ErrorCode::kCountMismatch, "Draco attribute accessors disagree on the count", dp);
        points = acc_count[ai];
        ids.emplace_back(static_cast<int>(id), acc_comps[ai]);
      }
      uint64_t n_indices = 0;
      if (member(pr, "indices") != nullptr) {
        if (acc_ct[indices] != 5121 && acc_ct[indices] != 5123 && acc_ct[indices] != 5125)
          return Error::make(ErrorCode::kInvalidValue, "indices must be unsigned byte, short or int", p + "/indices");
        n_indices = acc_count[indices];
      }
      FACET_TRY(draco_check(bin + view_off[view], view_len[view], ids, points, n_indices, dp));
    }
  }
  for (size_t i = 0; i < n_nodes; ++i) {
    const Json& nd = doc["nodes"][i];
    const std::string p = idx_ptr("nodes", i);
    FACET_TRY(check_index(nd, "mesh", p, n_meshes, false));
    FACET_TRY(check_index(nd, "camera", p, n_cams, false));
    FACET_TRY(check_index(nd, "skin", p, n_skins, false));
    const Json* ch = nullptr;
    FACET_TRY(get_array(nd, "children", p, &ch, false));
    for (size_t c = 0; c < ch->size(); ++c)
      if (!(*ch)[c].is_number_unsigned() || (*ch)[c].get<uint64_t>() >= n_nodes)
        return Error::make(ErrorCode::kIndexOutOfRange, "child node index out of range", p + "/children/" + std::to_string(c));
  }
  const size_t n_scenes = array_size(doc, "scenes");
  for (size_t i = 0; i < n_scenes; ++i) {
    const Json* ns = nullptr;
    FACET_TRY(get_array(doc["scenes"][i], "nodes", idx_ptr("scenes", i), &ns, false));
    for (size_t c = 0; c < ns->size(); ++c)
      if (!(*ns)[c].is_number_unsigned() || (*ns)[c].get<uint64_t>() >= n_nodes)
        return Error::make(ErrorCode::kIndexOutOfRange, "node index out of range", idx_ptr("scenes", i) + "/nodes/" + std::to_string(c));
  }
  FACET_TRY(check_index(doc, "scene", "", n_scenes, false));
  return {};
}

// Step 5 helpers: accessor data from the tinygltf model (after Draco decode).
struct AccessorSpec {
  int components;                 // 1 SCALAR, 2 VEC2, 3 VEC3
  std::vector<int> component_types;
};

// Reads accessor `index` into `out` as doubles-converted T. `want_elements` (elements, not
// values) must match when nonzero. The byte range is re-checked here because tinygltf may have
// replaced the buffer view (Draco).
template <typename T>
Error read_accessor(const tinygltf::Model& m, uint64_t index, const AccessorSpec& spec, uint64_t want_elements,
                    const std::string& ref_ptr, std::vector<T>* out) {
  out->clear();
  const std::string ap = "/accessors/" + std::to_string(index);
  if (index >= m.accessors.size()) return Error::make(ErrorCode::kIndexOutOfRange, "accessor index out of range", ref_ptr);
  const tinygltf::Accessor& a = m.accessors[index];
  if (a.sparse.isSparse) return Error::make(ErrorCode::kInvalidValue, "sparse accessor", ap);
  if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= m.bufferViews.size())
    return Error::make(ErrorCode::kDracoDecode, "accessor has no data (a failed Draco decode leaves it so)", ap);
  if (std::find(spec.component_types.begin(), spec.component_types.end(), a.componentType) == spec.component_types.end())
    return Error::make(ErrorCode::kInvalidValue, "componentType " + std::to_string(a.componentType) + " is not allowed here (referenced from " + ref_ptr + ")", ap + "/componentType");
  const int comps = a.type == TINYGLTF_TYPE_SCALAR ? 1 : a.type == TINYGLTF_TYPE_VEC2 ? 2 : a.type == TINYGLTF_TYPE_VEC3 ? 3 : a.type == TINYGLTF_TYPE_VEC4 ? 4 : 0;
  if (comps != spec.components)
    return Error::make(ErrorCode::kInvalidValue, "accessor must have " + std::to_string(spec.components) + " components (referenced from " + ref_ptr + ")", ap + "/type");
  if (a.normalized) return Error::make(ErrorCode::kInvalidValue, "accessor must not be normalized", ap + "/normalized");
  if (want_elements != 0 && a.count != want_elements)
    return Error::make(ErrorCode::kCountMismatch, "accessor holds " + std::to_string(a.count) + " elements, " + ref_ptr + " needs " +
                                                      std::to_string(want_elements), ap + "/count");
  const tinygltf::BufferView& v = m.bufferViews[static_cast<size_t>(a.bufferView)];
  if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= m.buffers.size()) return Error::make(ErrorCode::kIndexOutOfRange, "buffer out of range", ap);
  const std::vector<unsigned char>& buf = m.buffers[static_cast<size_t>(v.buffer)].data;
  const uint64_t cs = static_cast<uint64_t>(component_size(static_cast<uint64_t>(a.componentType)));
  const uint64_t elem = cs * static_cast<uint64_t>(comps);
  const uint64_t stride = v.byteStride != 0 ? v.byteStride : elem;
  const uint64_t count = a.count;
  if (count == 0) return Error::make(ErrorCode::kInvalidValue, "accessor is empty", ap);
  const uint64_t start = uint64_t{v.byteOffset} + a.byteOffset;
  if (v.byteOffset + v.byteLength > buf.size() || a.byteOffset + stride * (count - 1) + elem > v.byteLength)
    return Error::make(ErrorCode::kIndexOutOfRange, "accessor bytes lie outside its buffer view", ap);
  out->resize(static_cast<size_t>(count) * static_cast<size_t>(comps));
  for (uint64_t i = 0; i < count; ++i) {
    const unsigned char* e = buf.data() + start + i * stride;
    for (int c = 0; c < comps; ++c) {
      const unsigned char* q = e + static_cast<uint64_t>(c) * cs;
      T value{};
      switch (a.componentType) {
        case 5126: { float f; std::memcpy(&f, q, 4); if (!std::isfinite(f)) return Error::make(ErrorCode::kNonFinite, "NaN or infinity at element " + std::to_string(i) + " (referenced from " + ref_ptr + ")", ap); value = static_cast<T>(f); break; }
        case 5125: { uint32_t u; std::memcpy(&u, q, 4); value = static_cast<T>(u); break; }
        case 5123: { uint16_t u; std::memcpy(&u, q, 2); value = static_cast<T>(u); break; }
        case 5122: { int16_t s; std::memcpy(&s, q, 2); value = static_cast<T>(s); break; }
        case 5121: value = static_cast<T>(*q); break;
        case 5120: value = static_cast<T>(static_cast<int8_t>(*q)); break;
        default: return Error::make(ErrorCode::kInvalidValue, "bad componentType", ap);
      }
      (*out)[static_cast<size_t>(i) * static_cast<size_t>(comps) + static_cast<size_t>(c)] = value;
    }
  }
  return {};
}

const AccessorSpec kFloat1{1, {5126}}, kFloat2{2, {5126}}, kFloat3{3, {5126}};
const AccessorSpec kIndexSpec{1, {5121, 5123, 5125}};
const AccessorSpec kLandmarkSpec{1, {5120, 5122}};

Error check_indices(const std::vector<uint32_t>& idx, uint64_t bound, const std::string& ptr) {
  if (idx.size() % 3 != 0) return Error::make(ErrorCode::kCountMismatch, "triangle index count is not a multiple of 3", ptr);
  for (size_t i = 0; i < idx.size(); ++i)
    if (idx[i] >= bound)
      return Error::make(ErrorCode::kIndexOutOfRange, "triangle index " + std::to_string(idx[i]) + " at " + std::to_string(i) +
                                                          " >= vertex count " + std::to_string(bound), ptr);
  return {};
}

// Accessor index member of the extension, then its data.
template <typename T>
Error read_ext_accessor(const tinygltf::Model& m, const Json& obj, const char* key, const std::string& ptr, const AccessorSpec& spec,
                        uint64_t want_elements, std::vector<T>* out) {
  uint64_t idx = 0;
  FACET_TRY(get_uint(obj, key, ptr, m.accessors.empty() ? 0 : m.accessors.size() - 1, &idx, true, 0, ErrorCode::kIndexOutOfRange));
  if (m.accessors.empty()) return Error::make(ErrorCode::kIndexOutOfRange, "the asset has no accessors", ptr + "/" + key);
  return read_accessor(m, idx, spec, want_elements, ptr + "/" + key, out);
}

// An image reference object {image, width, height, channels} at JSON pointer `p`.
Error read_image_obj(const tinygltf::Model& m, const Json* r, const std::string& p, Image* out) {
  if (!r->is_object()) return Error::make(ErrorCode::kInvalidValue, "must be an object", p);
  uint64_t index = 0;
  if (m.images.empty()) return Error::make(ErrorCode::kIndexOutOfRange, "the asset has no images", p + "/image");
  FACET_TRY(get_uint(*r, "image", p, m.images.size() - 1, &index));
  FACET_TRY(get_u32(*r, "width", p, kMaxImageDimensionPx, &out->width_px, true, 0, ErrorCode::kLimitExceeded));
  FACET_TRY(get_u32(*r, "height", p, kMaxImageDimensionPx, &out->height_px, true, 0, ErrorCode::kLimitExceeded));
  FACET_TRY(get_u32(*r, "channels", p, 4, &out->channels, true, 0, ErrorCode::kInvalidValue));
  if (out->width_px == 0 || out->height_px == 0 || out->channels == 0)
    return Error::make(ErrorCode::kInvalidValue, "width, height and channels must be >= 1", p);
  if (uint64_t{out->width_px} * out->height_px > kMaxImagePixels)
    return Error::make(ErrorCode::kLimitExceeded, "declared image size is beyond the limit", p);
  const tinygltf::Image& im = m.images[index];
  const std::string ip = "/images/" + std::to_string(index);
  if (im.mimeType != "image/png" && im.mimeType != "image/jpeg")
    return Error::make(ErrorCode::kInvalidValue, "mimeType must be image/png or image/jpeg", ip + "/mimeType");
  if (im.bufferView < 0 || static_cast<size_t>(im.bufferView) >= m.bufferViews.size())
    return Error::make(ErrorCode::kIndexOutOfRange, "image has no buffer view", ip);
  const tinygltf::BufferView& v = m.bufferViews[static_cast<size_t>(im.bufferView)];
  if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= m.buffers.size() ||
      v.byteOffset + v.byteLength > m.buffers[static_cast<size_t>(v.buffer)].data.size())
    return Error::make(ErrorCode::kIndexOutOfRange, "image bytes lie outside the buffer", ip);
  const auto& buf = m.buffers[static_cast<size_t>(v.buffer)].data;
  out->name = im.name;
  out->mime_type = im.mimeType;
  out->encoded.assign(buf.begin() + static_cast<std::ptrdiff_t>(v.byteOffset),
                      buf.begin() + static_cast<std::ptrdiff_t>(v.byteOffset + v.byteLength));
  return {};
}

Error read_image_ref(const tinygltf::Model& m, const Json& obj, const char* key, const std::string& ptr, Image* out) {
  const Json* r = nullptr;
  FACET_TRY(get_object(obj, key, ptr, &r));
  return read_image_obj(m, r, ptr + "/" + key, out);
}

Error read_primitive0(const tinygltf::Model& m, uint64_t mesh, const std::string& ptr, const tinygltf::Primitive** out) {
  const tinygltf::Mesh& me = m.meshes[mesh];
  if (me.primitives.size() != 1)
    return Error::make(ErrorCode::kCountMismatch, "mesh must have exactly one primitive", "/meshes/" + std::to_string(mesh) + "/primitives");
  const tinygltf::Primitive& p = me.primitives[0];
  if (p.mode != TINYGLTF_MODE_TRIANGLES) return Error::make(ErrorCode::kInvalidValue, "primitive mode must be TRIANGLES (4)", ptr);
  if (p.indices < 0) return Error::make(ErrorCode::kMissingProperty, "primitive needs indices", "/meshes/" + std::to_string(mesh) + "/primitives/0");
  *out = &p;
  return {};
}

Error attribute(const tinygltf::Primitive& p, const char* name, uint64_t mesh, uint64_t* out) {
  auto it = p.attributes.find(name);
  if (it == p.attributes.end() || it->second < 0)
    return Error::make(ErrorCode::kMissingProperty, std::string("primitive needs the ") + name + " attribute",
                       "/meshes/" + std::to_string(mesh) + "/primitives/0/attributes");
  *out = static_cast<uint64_t>(it->second);
  return {};
}

Error read_camera(const tinygltf::Model& m, const Json& cj, const std::string& p, Camera* c) {
  if (!cj.is_object()) return Error::make(ErrorCode::kInvalidValue, "must be an object", p);
  uint64_t node = 0, cam = 0;
  if (m.nodes.empty() || m.cameras.empty()) return Error::make(ErrorCode::kIndexOutOfRange, "the asset has no nodes or cameras", p);
  FACET_TRY(get_uint(cj, "node", p, m.nodes.size() - 1, &node));
  FACET_TRY(get_uint(cj, "camera", p, m.cameras.size() - 1, &cam));
  if (m.nodes[node].camera != static_cast<int>(cam))
    return Error::make(ErrorCode::kInvalidValue, "node " + std::to_string(node) + " does not carry camera " + std::to_string(cam), p + "/node");
  c->name = m.cameras[cam].name;
  uint32_t size[2];
  FACET_TRY(get_sizes(cj, "imageSize", p, 2, kMaxImageDimensionPx, size));
  c->image_width_px = size[0];
  c->image_height_px = size[1];
  double f[2], pp[2];
  FACET_TRY(get_numbers(cj, "focalLength", p, 2, f));
  FACET_TRY(get_numbers(cj, "principalPoint", p, 2, pp));
  if (!(f[0] > 0) || !(f[1] > 0)) return Error::make(ErrorCode::kInvalidValue, "focal lengths must be positive", p + "/focalLength");
  c->fx_px = f[0];
  c->fy_px = f[1];
  c->cx_px = pp[0];
  c->cy_px = pp[1];
  FACET_TRY(get_numbers(cj, "distortion", p, 5, c->distortion.data()));
  FACET_TRY(get_numbers(cj, "rotation", p, 9, c->R.data()));
  FACET_TRY(get_numbers(cj, "translation", p, 3, c->t.data()));
  return {};
}

Error parse_version(const Json& ext, uint32_t* major, uint32_t* minor) {
  std::string v;
  FACET_TRY(get_string(ext, "version", kExt, &v));
  const size_t dot = v.find('.');
  // Decimal numbers without leading zeros ("1.03" would read as 1.3, "01.3" as 1.3).
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 6 && (s.size() == 1 || s[0] != '0') &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (dot == std::string::npos || !digits(v.substr(0, dot)) || !digits(v.substr(dot + 1)))
    return Error::make(ErrorCode::kInvalidValue,
                       "version must be \"MAJOR.MINOR\", each a decimal number of 1-6 digits without leading zeros, is \"" +
                           v + "\"",
                       kExt + "/version");
  *major = static_cast<uint32_t>(std::stoul(v.substr(0, dot)));
  *minor = static_cast<uint32_t>(std::stoul(v.substr(dot + 1)));
  if (*major != kExtensionVersionMajor)
    return Error::make(ErrorCode::kUnsupportedVersion, "extension version " + v + " is not supported; this library reads " +
                                                           std::to_string(kExtensionVersionMajor) + ".x", kExt + "/version");
  return {};
}

// The extension MUST be listed in extensionsUsed and MUST NOT be in extensionsRequired (a plain
// glTF viewer has to open the file). Of the extensions a file may require, this reader supports
// KHR_draco_mesh_compression alone (glTF 2.0: a reader refuses a file that requires an extension
// it does not support), and a Draco-compressed primitive, which has no uncompressed fallback,
// needs it required (as KHR_draco_mesh_compression demands).
Error check_extension_lists(const Json& doc) {
  auto lists = [&doc](const char* key, const char* name) {
    const Json* a = member(doc, key);
    if (a == nullptr || !a->is_array()) return false;
    return std::any_of(a->begin(), a->end(), [name](const Json& e) { return e.is_string() && e.get<std::string>() == name; });
  };
  const Json* used = member(doc, "extensionsUsed");
  if (used != nullptr && !used->is_array()) return Error::make(ErrorCode::kNotGltf, "must be an array", "/extensionsUsed");
  if (!lists("extensionsUsed", kExtensionName))
    return Error::make(ErrorCode::kMissingProperty, "extensionsUsed must list FACET_talking_head", "/extensionsUsed");
  if (lists("extensionsRequired", kExtensionName))
    return Error::make(ErrorCode::kInvalidValue, "FACET_talking_head must not be in extensionsRequired: plain glTF viewers must open the asset", "/extensionsRequired");
  if (const Json* req = member(doc, "extensionsRequired")) {
    if (!req->is_array()) return Error::make(ErrorCode::kNotGltf, "must be an array", "/extensionsRequired");
    for (size_t i = 0; i < req->size(); ++i) {
      const Json& e = (*req)[i];
      if (!e.is_string()) return Error::make(ErrorCode::kInvalidValue, "must be a string", "/extensionsRequired/" + std::to_string(i));
      if (e.get<std::string>() != kDracoExtension)
        return Error::make(ErrorCode::kInvalidValue,
                           "the file requires the extension '" + e.get<std::string>() + "', which this reader does not support",
                           "/extensionsRequired/" + std::to_string(i));
    }
  }
  const bool draco_required = lists("extensionsRequired", kDracoExtension);
  if (const Json* meshes = member(doc, "meshes"); meshes != nullptr && meshes->is_array() && !draco_required)
    for (size_t m = 0; m < meshes->size(); ++m) {
      const Json* prims = member((*meshes)[m], "primitives");
      if (prims == nullptr || !prims->is_array()) continue;
      for (size_t k = 0; k < prims->size(); ++k) {
        const Json* exts = member((*prims)[k], "extensions");
        if (exts != nullptr && member(*exts, kDracoExtension) != nullptr)
          return Error::make(ErrorCode::kInvalidValue,
                             "a Draco-compressed primitive has no uncompressed fallback: KHR_draco_mesh_compression "
                             "must be in extensionsRequired",
                             "/meshes/" + std::to_string(m) + "/primitives/" + std::to_string(k) + "/extensions");
      }
    }
  return {};
}

// Each POSITION morph target k of the face primitive MUST equal u_k * sqrt(lambda_k), so a plain
// glTF viewer's weight w_k is the shape coefficient s_k. Tolerance: 1e-4 of the mode's standard
// deviation plus 1e-7 m (float rounding of another writer).
Error check_morph_targets(const tinygltf::Model& m, const tinygltf::Primitive& face, const ShapeModel& s, const std::string& fp);

// Step 5: the extension and the accessors it names.
Error read_extension(const Json& doc, const Json& ext, const tinygltf::Model& m, Asset* a) {
  FACET_TRY(parse_version(ext, &a->version_major, &a->version_minor));
  const Json* subj = nullptr;
  FACET_TRY(get_object(ext, "subject", kExt, &subj));
  FACET_TRY(get_string(*subj, "name", kExt + "/subject", &a->subject.name, false));
  FACET_TRY(get_string(*subj, "language", kExt + "/subject", &a->subject.language, false));
  FACET_TRY(get_string(*subj, "landmarkMarkup", kExt + "/subject", &a->subject.landmark_markup, false));
  FACET_TRY(get_string(*subj, "generator", kExt + "/subject", &a->subject.generator, false));
  double fr = 0;
  FACET_TRY(get_number(ext, "frameRate", kExt, &fr));
  if (!(fr > 0) || fr > 1000) return Error::make(ErrorCode::kInvalidValue, "frameRate must be in (0, 1000]", kExt + "/frameRate");
  a->frame_rate_hz = static_cast<float>(fr);

  // Shape model: counts first (declared, bounded), then the data that must agree with them.
  const Json* shape = nullptr;
  FACET_TRY(get_object(ext, "shape", kExt, &shape));
  const std::string sp = kExt + "/shape";
  ShapeModel& s = a->shape;
  FACET_TRY(get_u32(*shape, "vertexCount", sp, kMaxVertices, &s.vertex_count, true, 0, ErrorCode::kLimitExceeded));
  FACET_TRY(get_u32(*shape, "modeCount", sp, kMaxModes, &s.mode_count, true, 0, ErrorCode::kLimitExceeded));
  if (s.vertex_count == 0) return Error::make(ErrorCode::kInvalidValue, "vertexCount must be >= 1", sp + "/vertexCount");
  const uint64_t L = s.vertex_count, K = s.mode_count;
  uint64_t mesh = 0, node = 0;
  if (m.meshes.empty() || m.nodes.empty()) return Error::make(ErrorCode::kMissingProperty, "the asset has no meshes or nodes", kExt + "/mesh");
  FACET_TRY(get_uint(ext, "mesh", kExt, m.meshes.size() - 1, &mesh));
  FACET_TRY(get_uint(ext, "node", kExt, m.nodes.size() - 1, &node));
  if (m.nodes[node].mesh != static_cast<int>(mesh))
    return Error::make(ErrorCode::kInvalidValue, "node does not carry the face mesh", kExt + "/node");
  const tinygltf::Primitive* face = nullptr;
  FACET_TRY(read_primitive0(m, mesh, kExt + "/mesh", &face));
  uint64_t pos_acc = 0;
  FACET_TRY(attribute(*face, "POSITION", mesh, &pos_acc));
  const std::string fp = "/meshes/" + std::to_string(mesh) + "/primitives/0";
  FACET_TRY(read_accessor(m, pos_acc, kFloat3, L, fp + "/attributes/POSITION", &s.mean));
  FACET_TRY(read_accessor(m, static_cast<uint64_t>(face->indices), kIndexSpec, 0, fp + "/indices", &s.triangles));
  FACET_TRY(check_indices(s.triangles, L, fp + "/indices"));
  if (face->targets.size() != K)
    return Error::make(ErrorCode::kCountMismatch, "face primitive has " + std::to_string(face->targets.size()) + " morph targets, modeCount is " + std::to_string(K), fp + "/targets");
  if (K > 0) {
    FACET_TRY(read_ext_accessor(m, *shape, "modes", sp, kFloat3, K * L, &s.modes));
    FACET_TRY(read_ext_accessor(m, *shape, "eigenvalues", sp, kFloat1, K, &s.eigenvalues));
  }
  FACET_TRY(read_ext_accessor(m, *shape, "landmarkIds", sp, kLandmarkSpec, L, &s.landmark_ids));
  if (K > 0) FACET_TRY(check_morph_targets(m, *face, s, fp));

  // Rigid part (optional): rigidMesh, rigidNode and rigid come together.
  const bool has_rigid_mesh = member(ext, "rigidMesh") != nullptr;
  for (const char* key : {"rigidNode", "rigid"})
    if (member(ext, key) != nullptr && !has_rigid_mesh)
      return Error::make(ErrorCode::kMissingProperty, std::string("required property 'rigidMesh' is missing ('") + key + "' needs it)", kExt);
  if (has_rigid_mesh) {
    uint64_t rmesh = 0, rnode = 0;
    FACET_TRY(get_uint(ext, "rigidMesh", kExt, m.meshes.size() - 1, &rmesh));
    FACET_TRY(get_uint(ext, "rigidNode", kExt, m.nodes.size() - 1, &rnode));
    if (m.nodes[rnode].mesh != static_cast<int>(rmesh))
      return Error::make(ErrorCode::kInvalidValue, "rigidNode does not carry the rigid mesh", kExt + "/rigidNode");
    const tinygltf::Primitive* rp = nullptr;
    FACET_TRY(read_primitive0(m, rmesh, kExt + "/rigidMesh", &rp));
    const std::string rpp = "/meshes/" + std::to_string(rmesh) + "/primitives/0";
    uint64_t acc = 0;
    FACET_TRY(attribute(*rp, "POSITION", rmesh, &acc));
    FACET_TRY(read_accessor(m, acc, kFloat3, 0, rpp + "/attributes/POSITION", &a->rigid.positions));
    const uint64_t R = a->rigid.positions.size() / 3;
    FACET_TRY(attribute(*rp, "TEXCOORD_0", rmesh, &acc));
    FACET_TRY(read_accessor(m, acc, kFloat2, R, rpp + "/attributes/TEXCOORD_0", &a->rigid.uv0));
    FACET_TRY(attribute(*rp, "TEXCOORD_1", rmesh, &acc));
    FACET_TRY(read_accessor(m, acc, kFloat2, R, rpp + "/attributes/TEXCOORD_1", &a->rigid.uv1));
    FACET_TRY(read_accessor(m, static_cast<uint64_t>(rp->indices), kIndexSpec, 0, rpp + "/indices", &a->rigid.triangles));
    FACET_TRY(check_indices(a->rigid.triangles, R, rpp + "/indices"));
    const Json* rigid = nullptr;
    FACET_TRY(get_object(ext, "rigid", kExt, &rigid));
    FACET_TRY(read_ext_accessor(m, *rigid, "landmarkIds", kExt + "/rigid", kLandmarkSpec, R, &a->rigid.landmark_ids));
    a->draco_rigid = rp->extensions.count(kDracoExtension) != 0;
  }

  // Cameras.
  const Json* cams = nullptr;
  FACET_TRY(get_array(ext, "cameras", kExt, &cams));
  if (cams->size() != 2) return Error::make(ErrorCode::kCountMismatch, "cameras must hold 2 entries (frontal, half-profile)", kExt + "/cameras");
  for (size_t i = 0; i < 2; ++i) FACET_TRY(read_camera(m, (*cams)[i], kExt + "/cameras/" + std::to_string(i), &a->cameras[i]));

  // Prototypes.
  const Json* protos = nullptr;
  FACET_TRY(get_object(ext, "prototypes", kExt, &protos));
  const std::string pp = kExt + "/prototypes";
  FACET_TRY(get_u32(*protos, "count", pp, kMaxPrototypes, &a->prototype_count, true, 0, ErrorCode::kLimitExceeded));
  const uint64_t N = a->prototype_count;
  if (N == 0) return Error::make(ErrorCode::kInvalidValue, "count must be >= 1", pp + "/count");
  FACET_TRY(get_u32(*protos, "reference", pp, N - 1, &a->reference_prototype));
  const Json* frame_ids = nullptr;
  FACET_TRY(get_array(*protos, "frameIds", pp, &frame_ids));
  if (frame_ids->size() != N) return Error::make(ErrorCode::kCountMismatch, "frameIds must hold count entries", pp + "/frameIds");
  a->prototype_frame_ids.resize(N);
  for (size_t i = 0; i < N; ++i) {
    const Json& f = (*frame_ids)[i];
    if (!f.is_number_unsigned() || f.get<uint64_t>() > 0xFFFFFFFFull)
      return Error::make(ErrorCode::kInvalidValue, "frame id must be an unsigned 32-bit integer", pp + "/frameIds/" + std::to_string(i));
    a->prototype_frame_ids[i] = static_cast<uint32_t>(f.get<uint64_t>());
  }
  if (N * K > 0) FACET_TRY(read_ext_accessor(m, *protos, "shapeCoefficients", pp, kFloat1, N * K, &a->prototype_shape_coefficients));

  // Views.
  const Json* views = nullptr;
  FACET_TRY(get_array(ext, "views", kExt, &views));
  if (views->size() != 2) return Error::make(ErrorCode::kCountMismatch, "views must hold 2 entries (frontal, half-profile)", kExt + "/views");
  for (size_t vi = 0; vi < 2; ++vi) {
    const Json& vj = (*views)[vi];
    const std::string vp = kExt + "/views/" + std::to_string(vi);
    if (!vj.is_object()) return Error::make(ErrorCode::kInvalidValue, "must be an object", vp);
    ViewLayout& v = a->views[vi];
    uint32_t cam = 0;
    FACET_TRY(get_u32(vj, "camera", vp, 1, &cam));
    if (cam != vi) return Error::make(ErrorCode::kInvalidValue, "view i uses camera i", vp + "/camera");
    uint32_t texcoord = 0;
    FACET_TRY(get_u32(vj, "texcoord", vp, 1, &texcoord, true, 0, ErrorCode::kInvalidValue));
    if (texcoord != vi)
      return Error::make(ErrorCode::kInvalidValue, "view i is sampled through TEXCOORD_i of the face primitive", vp + "/texcoord");
    uint32_t size[2];
    FACET_TRY(get_sizes(vj, "size", vp, 2, kMaxImageDimensionPx, size));
    v.width_px = size[0];
    v.height_px = size[1];
    FACET_TRY(get_numbers(vj, "origin", vp, 2, v.origin_px.data()));
    FACET_TRY(get_number(vj, "scale", vp, &v.scale));
    if (!(v.scale > 0)) return Error::make(ErrorCode::kInvalidValue, "scale must be positive", vp + "/scale");
    FACET_TRY(read_ext_accessor(m, vj, "vertices", vp, kFloat2, L, &v.vertices_px));
    if (member(vj, "triangles") != nullptr) {
      FACET_TRY(read_ext_accessor(m, vj, "triangles", vp, kIndexSpec, 0, &v.triangles));
      FACET_TRY(check_indices(v.triangles, L, vp + "/triangles"));
    }
    FACET_TRY(read_image_ref(m, vj, "mask", vp, &v.mask));
    FACET_TRY(read_image_ref(m, vj, "referenceFrame", vp, &v.reference_frame));
    if (member(vj, "backgroundFrame") != nullptr)
      FACET_TRY(read_image_ref(m, vj, "backgroundFrame", vp, &v.background_frame));
    const Json* pr = nullptr;
    FACET_TRY(get_array(vj, "prototypes", vp, &pr));
    if (pr->size() != N)
      return Error::make(ErrorCode::kCountMismatch, "prototypes holds " + std::to_string(pr->size()) + " images, prototypes.count is " + std::to_string(N), vp + "/prototypes");
    v.prototypes.resize(N);
    for (size_t p = 0; p < N; ++p) {
      FACET_TRY(read_image_obj(m, &(*pr)[p], vp + "/prototypes/" + std::to_string(p), &v.prototypes[p]));
    }
  }

  // Phonemes.
  const Json* ph = nullptr;
  FACET_TRY(get_object(ext, "phonemes", kExt, &ph));
  const std::string php = kExt + "/phonemes";
  PhonemeModel& pm = a->phonemes;
  const Json* classes = nullptr;
  FACET_TRY(get_array(*ph, "classes", php, &classes));
  if (classes->empty() || classes->size() > kMaxPhonemeClasses)
    return Error::make(ErrorCode::kInvalidValue, "classes must hold 1.." + std::to_string(kMaxPhonemeClasses) + " names", php + "/classes");
  for (size_t c = 0; c < classes->size(); ++c) {
    if (!(*classes)[c].is_string()) return Error::make(ErrorCode::kInvalidValue, "class name must be a string", php + "/classes/" + std::to_string(c));
    pm.class_names.push_back((*classes)[c].get<std::string>());
  }
  const uint64_t C = pm.class_names.size();
  FACET_TRY(get_u32(*ph, "silenceClass", php, C - 1, &pm.silence_class));
  const Json* inv = nullptr;
  FACET_TRY(get_array(*ph, "inventory", php, &inv));
  for (size_t i = 0; i < inv->size(); ++i) {
    const std::string ip = php + "/inventory/" + std::to_string(i);
    const Json& e = (*inv)[i];
    if (!e.is_object()) return Error::make(ErrorCode::kInvalidValue, "must be an object", ip);
    std::string sym;
    uint32_t cls = 0;
    FACET_TRY(get_string(e, "symbol", ip, &sym));
    FACET_TRY(get_u32(e, "class", ip, C - 1, &cls));
    pm.inventory.emplace_back(sym, cls);
  }
  FACET_TRY(get_u32(*ph, "parameterCount", php, kMaxModes + kMaxPrototypes, &pm.parameter_count, true, 0, ErrorCode::kLimitExceeded));
  if (pm.parameter_count > 0) {
    FACET_TRY(read_ext_accessor(m, *ph, "means", php, kFloat1, C * pm.parameter_count, &pm.means));
    FACET_TRY(read_ext_accessor(m, *ph, "variances", php, kFloat1, C * pm.parameter_count, &pm.variances));
  }
  double smooth = 0;
  FACET_TRY(get_number(*ph, "smoothness", php, &smooth));
  if (smooth < 0) return Error::make(ErrorCode::kInvalidValue, "smoothness must be >= 0", php + "/smoothness");
  pm.smoothness = static_cast<float>(smooth);
  FACET_TRY(get_u32(*ph, "smoothnessOrder", php, 2, &pm.smoothness_order, false, 2, ErrorCode::kInvalidValue));
  if (pm.smoothness_order == 0) return Error::make(ErrorCode::kInvalidValue, "smoothnessOrder must be 1 or 2", php + "/smoothnessOrder");
  if (member(*ph, "smoothnessWeights") != nullptr) {
    if (pm.parameter_count == 0)
      return Error::make(ErrorCode::kCountMismatch, "smoothnessWeights needs parameterCount >= 1", php + "/smoothnessWeights");
    FACET_TRY(read_ext_accessor(m, *ph, "smoothnessWeights", php, kFloat1, pm.parameter_count, &pm.smoothness_weights));
    for (size_t d = 0; d < pm.smoothness_weights.size(); ++d)
      if (!(pm.smoothness_weights[d] > 0))
        return Error::make(ErrorCode::kInvalidValue, "smoothness weights must be > 0",
                           php + "/smoothnessWeights");
  }
  if (member(*ph, "shapeCovariances") != nullptr) {
    const uint64_t K = a->shape.mode_count;
    if (K == 0 || pm.parameter_count == 0)
      return Error::make(ErrorCode::kCountMismatch, "shapeCovariances needs shape modes and parameterCount >= 1",
                         php + "/shapeCovariances");
    FACET_TRY(read_ext_accessor(m, *ph, "shapeCovariances", php, kFloat1, C * K * K, &pm.shape_covariances));
  }
  {
    const bool t = member(*ph, "dominanceTargets") != nullptr, w = member(*ph, "dominanceWeights") != nullptr,
               g = member(*ph, "dominanceTiming") != nullptr;
    if (t || w || g) {
      if (!(t && w && g)) {
        const char* missing = !t ? "dominanceTargets" : !w ? "dominanceWeights" : "dominanceTiming";
        return Error::make(ErrorCode::kMissingProperty,
                           std::string("required property '") + missing +
                               "' is missing (dominanceTargets, dominanceWeights and dominanceTiming come together)",
                           php);
      }
      if (pm.parameter_count == 0)
        return Error::make(ErrorCode::kCountMismatch, "the dominance model needs parameterCount >= 1",
                           php + "/dominanceTargets");
      const uint64_t D = pm.parameter_count;
      FACET_TRY(read_ext_accessor(m, *ph, "dominanceTargets", php, kFloat1, C * D, &pm.dominance_targets));
      FACET_TRY(read_ext_accessor(m, *ph, "dominanceWeights", php, kFloat1, C * D, &pm.dominance_weights));
      FACET_TRY(read_ext_accessor(m, *ph, "dominanceTiming", php, kFloat1, C * 3, &pm.dominance_timing));
    }
  }
  if (member(*ph, "shapeTexture") != nullptr) {
    const Json* st = nullptr;
    const std::string sp = php + "/shapeTexture";
    FACET_TRY(get_object(*ph, "shapeTexture", php, &st));
    const uint64_t K = a->shape.mode_count, D = pm.parameter_count;
    if (K == 0 || D <= K)
      return Error::make(ErrorCode::kCountMismatch, "the texture by shape needs shape modes and prototypes", sp);
    uint32_t rows = 0;
    FACET_TRY(get_u32(*st, "rows", sp, kMaxShapeTextureRows, &rows, true, 0, ErrorCode::kLimitExceeded));
    if (rows == 0) return Error::make(ErrorCode::kInvalidValue, "rows must be >= 1", sp + "/rows");
    FACET_TRY(read_ext_accessor(m, *st, "table", sp, kFloat1, uint64_t{rows} * D, &pm.shape_texture_table));
    FACET_TRY(read_ext_accessor(m, *st, "scale", sp, kFloat1, K, &pm.shape_texture_scale));
    for (float v : pm.shape_texture_scale)
      if (!(v > 0)) return Error::make(ErrorCode::kInvalidValue, "the scale must be > 0", sp + "/scale");
    FACET_TRY(get_u32(*st, "neighbours", sp, rows, &pm.shape_texture_neighbours, true, 0, ErrorCode::kInvalidValue));
    if (pm.shape_texture_neighbours == 0)
      return Error::make(ErrorCode::kInvalidValue, "neighbours must be >= 1", sp + "/neighbours");
    double blend = 0;
    FACET_TRY(get_number(*st, "blend", sp, &blend));
    if (!(blend >= 0 && blend <= 1)) return Error::make(ErrorCode::kInvalidValue, "blend must lie in [0, 1]", sp + "/blend");
    pm.shape_texture_blend = static_cast<float>(blend);
  }

  // Other root extensions are kept verbatim.
  Json others = doc["extensions"];
  others.erase(kExtensionName);
  a->other_extensions_json = others.empty() ? std::string() : others.dump();
  return {};
}

Error check_morph_targets(const tinygltf::Model& m, const tinygltf::Primitive& face, const ShapeModel& s, const std::string& fp) {
  const size_t L = s.vertex_count;
  std::vector<float> target;
  for (size_t k = 0; k < face.targets.size(); ++k) {
    const std::string tp = fp + "/targets/" + std::to_string(k) + "/POSITION";
    auto it = face.targets[k].find("POSITION");
    if (it == face.targets[k].end() || it->second < 0)
      return Error::make(ErrorCode::kMissingProperty, "morph target needs a POSITION accessor", fp + "/targets/" + std::to_string(k));
    FACET_TRY(read_accessor(m, static_cast<uint64_t>(it->second), kFloat3, L, tp, &target));
    // A mode whose eigenvalue is not > 0 has no sqrt(eigenvalue) to compare with: the validator
    // names that cause (FACET_EIGENVALUE_NOT_POSITIVE) instead of a mismatch it would imply here.
    if (!(s.eigenvalues[k] > 0.0f) || !std::isfinite(s.eigenvalues[k])) continue;
    const double sd = std::sqrt(static_cast<double>(s.eigenvalues[k]));
    const double tol = 1e-4 * sd + 1e-7;
    for (size_t j = 0; j < 3 * L; ++j) {
      const double want = static_cast<double>(s.modes[k * 3 * L + j]) * sd;
      if (std::fabs(static_cast<double>(target[j]) - want) > tol)
        return Error::make(ErrorCode::kInvalidValue, "morph target " + std::to_string(k) + " value " + std::to_string(j) +
                                                         " is not mode " + std::to_string(k) + " times sqrt(eigenvalue)", tp);
    }
  }
  return {};
}

Error read_impl(const uint8_t* data, size_t size, Asset* out) {
  GlbChunks chunks;
  FACET_TRY(parse_glb(data, size, &chunks));
  const char* text = reinterpret_cast<const char*>(chunks.json);
  if (json_nesting_depth(text, chunks.json_size) > kMaxJsonDepth)
    return Error::make(ErrorCode::kLimitExceeded, "JSON nesting deeper than " + std::to_string(kMaxJsonDepth), "glb:json");
  Json doc = Json::parse(text, text + chunks.json_size, nullptr, false);
  if (doc.is_discarded())
    return Error::make(ErrorCode::kJsonParse,
                       "the JSON chunk is not valid JSON: " + json_syntax_error(text, chunks.json_size) +
                           " (the chunk starts at byte 20 of the file)",
                       "glb:json");
  if (!doc.is_object()) return Error::make(ErrorCode::kNotGltf, "the JSON is not an object", "");
  const Json* asset = member(doc, "asset");
  const Json* ver = asset ? member(*asset, "version") : nullptr;
  if (ver == nullptr || !ver->is_string()) return Error::make(ErrorCode::kNotGltf, "no asset.version: not a glTF document", "/asset");
  const std::string gv = ver->get<std::string>();
  if (gv.rfind("2.", 0) != 0) return Error::make(ErrorCode::kNotGltf, "glTF version " + gv + ", expected 2.x", "/asset/version");
  const Json* exts = member(doc, "extensions");
  const Json* ext = exts ? member(*exts, kExtensionName) : nullptr;
  if (ext == nullptr) return Error::make(ErrorCode::kNotFacetAsset, "a glTF without the FACET_talking_head extension: not a Facet asset", "/extensions");
  if (!exts->is_object() || !ext->is_object()) return Error::make(ErrorCode::kInvalidValue, "the extension must be an object", kExt);
  uint32_t major = 0, minor = 0;
  FACET_TRY(parse_version(*ext, &major, &minor));
  FACET_TRY(check_extension_lists(doc));
  FACET_TRY(check_structure(doc, chunks.bin_size, chunks.bin));

  tinygltf::Model model;
  FACET_TRY(tinygltf_load_glb(data, size, &model));
  Asset a;
  FACET_TRY(read_extension(doc, *ext, model, &a));
  *out = std::move(a);
  return {};
}

}  // namespace

Error read_glb(const uint8_t* data, size_t size, Asset* out) {
  if (out == nullptr) return Error::make(ErrorCode::kInvalidArgument, "out is null");
  if (data == nullptr && size != 0) return Error::make(ErrorCode::kInvalidArgument, "data is null");
  try {
    return read_impl(data, size, out);
  } catch (const std::bad_alloc&) {
    return Error::make(ErrorCode::kLimitExceeded, "out of memory while reading");
  } catch (const std::exception& e) {
    return Error::make(ErrorCode::kInternal, std::string("unexpected exception while reading: ") + e.what());
  }
}

}  // namespace facet::format
