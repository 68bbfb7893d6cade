// Our own build of tinygltf, with KHR_draco_mesh_compression decoding enabled (the system's
// prebuilt libtinygltf has no Draco). Internal to facet_format; nothing else may compile
// tinygltf's implementation or link TinyGLTF::TinyGLTF into the same program.
#pragma once

#include <cstddef>
#include <cstdint>

#include "facet/format/error.h"

namespace tinygltf {
class Model;
}

namespace facet::format::detail {

// Parses a .glb whose container, indices and byte ranges were already checked by the caller.
// Images are not decoded (the asset keeps them encoded); no file system access is done.
// Draco primitives are decoded into new buffers; the caller must check the decoded accessors,
// since tinygltf reports a failed decode by leaving them without data.
Error tinygltf_load_glb(const uint8_t* data, size_t size, tinygltf::Model* model);

}  // namespace facet::format::detail
