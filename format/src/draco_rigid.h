// Draco (KHR_draco_mesh_compression) encoding of the rigid primitive, and a structural check of
// a Draco buffer before tinygltf decodes it. Internal to facet_format.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "facet/format/asset.h"
#include "facet/format/error.h"

namespace facet::format::detail {

struct DracoRigidIds {
  int position = -1;
  int texcoord0 = -1;
  int texcoord1 = -1;
};

// Encodes positions, uv0, uv1 and triangles losslessly (sequential connectivity, no quantization,
// so point order and float bits survive). `out` receives the Draco bitstream.
Error draco_encode_rigid(const RigidPart& rigid, std::vector<uint8_t>* out, DracoRigidIds* ids);

// Decodes the bitstream and checks what tinygltf's decoder assumes without checking: a mesh,
// every (unique id, component count) pair present with that count, `points` points and
// `indices` / 3 faces (indices 0 when the primitive has no indices accessor).
Error draco_check(const uint8_t* data, size_t size, const std::vector<std::pair<int, int>>& id_components,
                  uint64_t points, uint64_t indices, const std::string& pointer);

}  // namespace facet::format::detail
