// GLB container parsing and assembly (glTF 2.0 specification, section "Binary glTF Layout").
#include "glb_container.h"

#include <cstring>

namespace facet::format::detail {
namespace {

uint32_t read_u32(const uint8_t* p) {
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}
void put_u32(std::vector<uint8_t>* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>((v >> (8 * i)) & 0xFF));
}

}  // namespace

Error parse_glb(const uint8_t* data, size_t size, GlbChunks* out) {
  *out = GlbChunks{};
  if (data == nullptr || size < 12) {
    if (size >= 4 && data != nullptr && read_u32(data) == kGlbMagic)
      return Error::make(ErrorCode::kTruncated, "file ends inside the 12-byte GLB header", "glb:0");
    return Error::make(ErrorCode::kNotGlb, "not a binary glTF: shorter than the 12-byte header", "glb:0");
  }
  if (read_u32(data) != kGlbMagic) return Error::make(ErrorCode::kNotGlb, "not a binary glTF: magic is not 'glTF'", "glb:0");
  const uint32_t version = read_u32(data + 4);
  if (version != 2)
    return Error::make(ErrorCode::kNotGlb, "GLB container version " + std::to_string(version) + ", expected 2", "glb:4");
  const uint32_t length = read_u32(data + 8);
  if (length > kMaxGlbBytes)
    return Error::make(ErrorCode::kLimitExceeded, "declared GLB length " + std::to_string(length) + " exceeds the 1 GiB limit", "glb:8");
  if (length > size)
    return Error::make(ErrorCode::kTruncated, "header declares " + std::to_string(length) + " bytes, file has " + std::to_string(size), "glb:8");
  if (length < 20) return Error::make(ErrorCode::kTruncated, "GLB has no room for a JSON chunk", "glb:8");
  size_t pos = 12;
  int index = 0;
  while (pos < length) {
    const std::string where = "glb:" + std::to_string(pos);
    if (length - pos < 8) return Error::make(ErrorCode::kTruncated, "file ends inside a chunk header", where);
    const uint32_t chunk_len = read_u32(data + pos);
    const uint32_t chunk_type = read_u32(data + pos + 4);
    pos += 8;
    if (chunk_len > length - pos)
      return Error::make(ErrorCode::kTruncated, "chunk declares " + std::to_string(chunk_len) + " bytes, only " +
                                                    std::to_string(length - pos) + " remain", where);
    if (chunk_len % 4 != 0) return Error::make(ErrorCode::kNotGlb, "chunk length is not a multiple of 4", where);
    if (index == 0) {
      if (chunk_type != kChunkJson) return Error::make(ErrorCode::kNotGlb, "first chunk is not the JSON chunk", where);
      if (chunk_len == 0) return Error::make(ErrorCode::kJsonParse, "JSON chunk is empty", where);
      out->json = data + pos;
      out->json_size = chunk_len;
    } else if (index == 1 && chunk_type == kChunkBin) {
      out->bin = data + pos;
      out->bin_size = chunk_len;
    } else if (chunk_type == kChunkJson || chunk_type == kChunkBin) {
      return Error::make(ErrorCode::kNotGlb, "JSON or BIN chunk out of order or repeated", where);
    }  // other chunk types are ignored, as the glTF specification asks
    pos += chunk_len;
    ++index;
  }
  return {};
}

void assemble_glb(const std::string& json, const std::vector<uint8_t>& bin, std::vector<uint8_t>* out) {
  const size_t json_len = (json.size() + 3) & ~size_t{3};
  const size_t bin_len = (bin.size() + 3) & ~size_t{3};
  const size_t total = 12 + 8 + json_len + (bin.empty() ? 0 : 8 + bin_len);
  out->clear();
  out->reserve(total);
  put_u32(out, kGlbMagic);
  put_u32(out, 2);
  put_u32(out, static_cast<uint32_t>(total));
  put_u32(out, static_cast<uint32_t>(json_len));
  put_u32(out, kChunkJson);
  out->insert(out->end(), json.begin(), json.end());
  out->resize(out->size() + (json_len - json.size()), ' ');
  if (!bin.empty()) {
    put_u32(out, static_cast<uint32_t>(bin_len));
    put_u32(out, kChunkBin);
    out->insert(out->end(), bin.begin(), bin.end());
    out->resize(out->size() + (bin_len - bin.size()), 0);
  }
}

}  // namespace facet::format::detail
