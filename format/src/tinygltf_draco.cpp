// The single translation unit that compiles tinygltf (with Draco decoding) into facet_format.
#include "tinygltf_draco.h"

#include <exception>
#include <fstream>  // tinygltf needs it even with TINYGLTF_NO_FS
#include <string>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-variable"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#if defined(__clang__)
#pragma GCC diagnostic ignored "-Wunknown-warning-option"
#endif
#pragma GCC diagnostic ignored "-Wclass-memaccess"
#endif
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_ENABLE_DRACO
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace facet::format::detail {
namespace {

// Keeps images encoded: Facet decodes them itself, with its own size limits.
bool keep_image_encoded(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                        void*) {
  return true;
}

}  // namespace

Error tinygltf_load_glb(const uint8_t* data, size_t size, tinygltf::Model* model) {
  try {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keep_image_encoded, nullptr);
    std::string err, warn;
    const bool ok = loader.LoadBinaryFromMemory(model, &err, &warn, data, static_cast<unsigned int>(size), "",
                                                tinygltf::REQUIRE_VERSION);
    if (!ok) return Error::make(ErrorCode::kNotGltf, "tinygltf: " + (err.empty() ? std::string("parse failed") : err));
  } catch (const std::exception& e) {
    return Error::make(ErrorCode::kNotGltf, std::string("tinygltf: ") + e.what());
  } catch (...) {
    return Error::make(ErrorCode::kInternal, "tinygltf: unknown exception");
  }
  return {};
}

}  // namespace facet::format::detail
