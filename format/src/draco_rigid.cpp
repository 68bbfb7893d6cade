// Lossless Draco encoding of the rigid part and a pre-decode check of untrusted Draco data.
#include "draco_rigid.h"

#include <string>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wpedantic"
#endif
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace facet::format::detail {
namespace {

int add_float_attribute(draco::Mesh* mesh, draco::GeometryAttribute::Type type, const std::vector<float>& values,
                        int components) {
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, static_cast<uint8_t>(components), draco::DT_FLOAT32, false,
          static_cast<int64_t>(sizeof(float)) * components, 0);
  const auto n = static_cast<uint32_t>(values.size() / static_cast<size_t>(components));
  const int id = mesh->AddAttribute(ga, true, n);
  if (id < 0) return -1;
  draco::PointAttribute* att = mesh->attribute(id);
  for (uint32_t i = 0; i < n; ++i)
    att->SetAttributeValue(draco::AttributeValueIndex(i), &values[static_cast<size_t>(i) * static_cast<size_t>(components)]);
  return static_cast<int>(att->unique_id());
}

}  // namespace

Error draco_encode_rigid(const RigidPart& rigid, std::vector<uint8_t>* out, DracoRigidIds* ids) {
  const size_t n = rigid.positions.size() / 3;
  draco::Mesh mesh;
  mesh.set_num_points(static_cast<uint32_t>(n));
  for (size_t t = 0; t + 2 < rigid.triangles.size(); t += 3) {
    draco::Mesh::Face f;
    for (int k = 0; k < 3; ++k) f[k] = draco::PointIndex(rigid.triangles[t + static_cast<size_t>(k)]);
    mesh.AddFace(f);
  }
  ids->position = add_float_attribute(&mesh, draco::GeometryAttribute::POSITION, rigid.positions, 3);
  ids->texcoord0 = add_float_attribute(&mesh, draco::GeometryAttribute::TEX_COORD, rigid.uv0, 2);
  ids->texcoord1 = add_float_attribute(&mesh, draco::GeometryAttribute::TEX_COORD, rigid.uv1, 2);
  if (ids->position < 0 || ids->texcoord0 < 0 || ids->texcoord1 < 0)
    return Error::make(ErrorCode::kInternal, "Draco: cannot add an attribute");
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  encoder.SetSpeedOptions(10, 10);
  draco::EncoderBuffer buffer;
  const draco::Status st = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!st.ok()) return Error::make(ErrorCode::kInternal, std::string("Draco encoding failed: ") + st.error_msg());
  out->assign(reinterpret_cast<const uint8_t*>(buffer.data()),
              reinterpret_cast<const uint8_t*>(buffer.data()) + buffer.size());
  return {};
}

Error draco_check(const uint8_t* data, size_t size, const std::vector<std::pair<int, int>>& id_components,
                  uint64_t points, uint64_t indices, const std::string& pointer) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok() || type.value() != draco::TRIANGULAR_MESH)
    return Error::make(ErrorCode::kDracoDecode, "Draco data is not a triangular mesh", pointer);
  draco::Decoder decoder;
  auto result = decoder.DecodeMeshFromBuffer(&buffer);
  if (!result.ok()) return Error::make(ErrorCode::kDracoDecode, std::string("Draco decoding failed: ") + result.status().error_msg(), pointer);
  const draco::Mesh& mesh = *result.value();
  if (mesh.num_points() != points)
    return Error::make(ErrorCode::kDracoDecode, "Draco mesh has " + std::to_string(mesh.num_points()) +
                                                    " points, the accessors declare " + std::to_string(points), pointer);
  if (indices != 0 && uint64_t{mesh.num_faces()} * 3 != indices)
    return Error::make(ErrorCode::kDracoDecode, "Draco mesh has " + std::to_string(mesh.num_faces()) +
                                                    " faces, the indices accessor declares " + std::to_string(indices / 3), pointer);
  for (const auto& ic : id_components) {
    const draco::PointAttribute* att = mesh.GetAttributeByUniqueId(static_cast<uint32_t>(ic.first));
    if (att == nullptr)
      return Error::make(ErrorCode::kDracoDecode, "Draco mesh has no attribute with id " + std::to_string(ic.first), pointer);
    if (att->num_components() != ic.second)
      return Error::make(ErrorCode::kDracoDecode, "Draco attribute " + std::to_string(ic.first) + " has " +
                                                      std::to_string(int{att->num_components()}) + " components, expected " +
                                                      std::to_string(ic.second), pointer);
  }
  return {};
}

}  // namespace facet::format::detail
