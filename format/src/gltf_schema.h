// Names and fixed numbers of the .glb layout that write_glb produces and read_glb expects
// (FACET_talking_head specification, "Properties"). Internal to facet_format.
#pragma once

#include <cstdint>

namespace facet::format::detail {

constexpr int kFloat = 5126;
constexpr int kUnsignedInt = 5125;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedByte = 5121;
constexpr int kShort = 5122;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";
constexpr const char* kUnlitExtension = "KHR_materials_unlit";
constexpr const char* kExtPointer = "/extensions/FACET_talking_head";
// Limits the reader enforces before allocating (a declared count beyond them is kLimitExceeded).
constexpr uint32_t kMaxVertices = 1u << 20;
constexpr uint32_t kMaxModes = 4096;
constexpr uint32_t kMaxPrototypes = 4096;
constexpr uint32_t kMaxPhonemeClasses = 4096;
constexpr uint32_t kMaxShapeTextureRows = 1u << 20;   // rows of phonemes.shapeTexture

}  // namespace facet::format::detail
