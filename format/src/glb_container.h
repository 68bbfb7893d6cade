// The GLB container (glTF 2.0 binary): a 12-byte header, a JSON chunk, an optional BIN chunk.
// Internal to facet_format.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "facet/format/error.h"

namespace facet::format::detail {

constexpr uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;     // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;      // "BIN\0"
// Largest .glb this library reads or writes (also bounds every allocation of the reader).
constexpr uint64_t kMaxGlbBytes = 1ull << 30;

struct GlbChunks {
  const uint8_t* json = nullptr;
  size_t json_size = 0;
  const uint8_t* bin = nullptr;   // null when the file has no BIN chunk
  size_t bin_size = 0;
};

// Splits `data` into its chunks, checking magic, version, total and chunk lengths, chunk order
// and alignment. The chunk pointers point into `data`.
Error parse_glb(const uint8_t* data, size_t size, GlbChunks* out);

// Assembles a .glb from a JSON text and the binary chunk (either may need padding; done here).
void assemble_glb(const std::string& json, const std::vector<uint8_t>& bin, std::vector<uint8_t>* out);

}  // namespace facet::format::detail
