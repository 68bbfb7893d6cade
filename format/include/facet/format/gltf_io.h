// facet/format/gltf_io.h — write an Asset to a binary glTF (.glb) and read it back.
//
// The layout of the .glb is fixed by the FACET_talking_head specification
// (docs/extensions/FACET_talking_head/README.md): a face mesh with one POSITION morph target per
// shape mode, a rigid-part mesh, the prototype / mask / reference images, two cameras, and the
// root extension object that references accessors for all bulk data. Any glTF viewer opens the
// file as a textured face; Facet's tools read the extension.
//
//   facet::format::Asset asset = facet::format::make_synthetic_asset({});
//   facet::format::Error err = facet::format::write_glb_file(asset, "face.glb");
//   facet::format::Asset back;
//   if (err.ok()) err = facet::format::read_glb_file("face.glb", &back);
//   if (!err.ok()) std::fprintf(stderr, "%s\n", err.to_string().c_str());
//
// All functions are thread safe for distinct outputs (they share no state); none throws.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "facet/format/asset.h"
#include "facet/format/error.h"

namespace facet::format {

// Serializes `asset` into a .glb. `out` is cleared first and receives the complete file.
// The output is a pure function of the asset (same asset, same bytes).
// Contract: the asset's arrays must have the sizes asset.h documents (mean 3L, modes K*3L, ...);
// otherwise kCountMismatch / kInvalidArgument is returned and `out` is left empty. Non-finite
// numbers give kNonFinite. Semantic checks beyond that are validate()'s job.
Error write_glb(const Asset& asset, std::vector<uint8_t>* out);

// Parses a .glb from memory into `out` (overwritten). Safe on untrusted bytes: the container,
// JSON, every index and byte range, and every count is checked before it is used or allocated;
// a failure returns a named code and a JSON pointer to the offending place, never a crash.
// A valid glTF without the FACET_talking_head extension gives kNotFacetAsset; an extension of
// another major version gives kUnsupportedVersion. Images are kept encoded (see image_codec.h)
// and are not decoded here. Reading what write_glb wrote gives back an equal Asset (all floats
// bit-exact; the Draco rigid primitive, when used, is lossless).
Error read_glb(const uint8_t* data, size_t size, Asset* out);

// Reads a whole regular file into *out. kIoError when it cannot be opened or read or is not a
// regular file (a directory, a device such as /dev/zero, which would never end), kLimitExceeded
// when it is larger than max_bytes ("file is larger than the <limit_name> limit"). The error's
// pointer is the path. Nothing is read before these checks.
Error read_file_bytes(const std::string& path, uint64_t max_bytes, const std::string& limit_name,
                      std::vector<uint8_t>* out);

// read_file_bytes (1 GiB at most), then read_glb.
Error read_glb_file(const std::string& path, Asset* out);

// write_glb, then stores the bytes atomically: a temporary file in the same directory is
// written, flushed with fsync and renamed onto `path`, so readers never see a partial file. A
// file that is replaced keeps its permissions; a symbolic link at `path` is replaced by the file
// (its target is left as it was). A process killed between the temporary file's creation and the
// rename leaves that file ("PATH.tmp-XXXXXX") behind; nothing is left under `path` itself.
Error write_glb_file(const Asset& asset, const std::string& path);

}  // namespace facet::format
