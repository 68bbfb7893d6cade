// PNG / JPEG decoding (stb_image) with size checks before allocation, and deterministic PNG
// encoding (stb_image_write). The stb implementations are compiled here with static linkage so
// they never clash with another copy in a program that links facet_format.
#include "facet/format/image_codec.h"

#include <algorithm>
#include <cstring>
#include <string>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#endif
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STBI_NO_STDIO
#define STBI_NO_HDR
#define STBI_NO_LINEAR
#define STBI_MAX_DIMENSIONS 16384
#include <stb_image.h>
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace facet::format {
namespace {

bool is_png(const uint8_t* d, size_t n) {
  static const uint8_t kSig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  return n >= 8 && std::memcmp(d, kSig, 8) == 0;
}
bool is_jpeg(const uint8_t* d, size_t n) { return n >= 3 && d[0] == 0xFF && d[1] == 0xD8 && d[2] == 0xFF; }

// stb's reason for the last failure on this thread; never null, printable ASCII only (stb quotes
// an unknown PNG chunk's raw type bytes, which need not be text, let alone UTF-8).
std::string failure_reason() {
  const char* r = stbi_failure_reason();
  std::string s = r != nullptr ? r : "unknown reason";
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7E) c = '?';
  return s;
}

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<uint8_t>*>(context);
  const auto* p = static_cast<const uint8_t*>(data);
  out->insert(out->end(), p, p + size);
}

}  // namespace

Error probe_image(const uint8_t* data, size_t size, uint32_t* width_px, uint32_t* height_px,
                  uint32_t* channels) {
  if (data == nullptr || size == 0) return Error::make(ErrorCode::kImageDecode, "empty image data");
  if (!is_png(data, size) && !is_jpeg(data, size))
    return Error::make(ErrorCode::kImageDecode, "not a PNG or JPEG file (bad signature)");
  if (size > static_cast<size_t>(INT32_MAX))
    return Error::make(ErrorCode::kLimitExceeded, "image file larger than 2 GiB");
  int w = 0, h = 0, c = 0;
  if (!stbi_info_from_memory(data, static_cast<int>(size), &w, &h, &c)) {
    return Error::make(ErrorCode::kImageDecode,
                       std::string("image header does not parse: ") + failure_reason());
  }
  if (w <= 0 || h <= 0 || c <= 0) return Error::make(ErrorCode::kImageDecode, "image header gives an empty image");
  *width_px = static_cast<uint32_t>(w);
  *height_px = static_cast<uint32_t>(h);
  *channels = static_cast<uint32_t>(c);
  return {};
}

Error decode_image(const Image& image, std::vector<uint8_t>* pixels) {
  if (pixels == nullptr) return Error::make(ErrorCode::kInvalidArgument, "pixels is null");
  pixels->clear();
  if (image.channels < 1 || image.channels > 4)
    return Error::make(ErrorCode::kInvalidArgument, "declared channel count must be 1..4, is " +
                                                        std::to_string(image.channels));
  if (image.width_px == 0 || image.height_px == 0)
    return Error::make(ErrorCode::kInvalidArgument, "declared image size is zero");
  if (image.width_px > kMaxImageDimensionPx || image.height_px > kMaxImageDimensionPx ||
      uint64_t{image.width_px} * image.height_px > kMaxImagePixels)
    return Error::make(ErrorCode::kLimitExceeded, "declared image size " + std::to_string(image.width_px) +
                                                      "x" + std::to_string(image.height_px) + " is beyond the limit");
  const uint8_t* d = image.encoded.data();
  const size_t n = image.encoded.size();
  if (image.mime_type == "image/png") {
    if (!is_png(d, n)) return Error::make(ErrorCode::kImageDecode, "mime type is image/png but the data is not a PNG");
  } else if (image.mime_type == "image/jpeg") {
    if (!is_jpeg(d, n)) return Error::make(ErrorCode::kImageDecode, "mime type is image/jpeg but the data is not a JPEG");
  } else {
    return Error::make(ErrorCode::kInvalidArgument, "unsupported mime type '" + image.mime_type + "'");
  }
  uint32_t w = 0, h = 0, c = 0;
  Error e = probe_image(d, n, &w, &h, &c);
  if (!e.ok()) return e;
  if (w != image.width_px || h != image.height_px) {
    return Error::make(ErrorCode::kImageSize, "image is " + std::to_string(w) + "x" + std::to_string(h) +
                                                  ", declared " + std::to_string(image.width_px) + "x" +
                                                  std::to_string(image.height_px));
  }
  // A file too short for its pixels (beyond what deflate or JPEG entropy coding can compress) is
  // refused before the decoder allocates the pixel buffer: a 1 KB file cannot ask for gigabytes.
  const uint64_t decoded = uint64_t{w} * h * std::max<uint32_t>(c, image.channels);
  if (decoded > kMaxCompressionRatio * n + kCompressionSlackBytes)
    return Error::make(ErrorCode::kLimitExceeded, "image of " + std::to_string(n) + " bytes cannot hold " + std::to_string(w) +
                                                      "x" + std::to_string(h) + " pixels (more than " +
                                                      std::to_string(kMaxCompressionRatio) + ":1 compression)");
  // The header agrees with the declaration (which passed the limits), so decoding allocates at
  // most the declared size.
  int dw = 0, dh = 0, dc = 0;
  stbi_uc* px = stbi_load_from_memory(d, static_cast<int>(n), &dw, &dh, &dc, static_cast<int>(image.channels));
  if (px == nullptr)
    return Error::make(ErrorCode::kImageDecode, std::string("image does not decode: ") + failure_reason());
  if (static_cast<uint32_t>(dw) != image.width_px || static_cast<uint32_t>(dh) != image.height_px) {
    stbi_image_free(px);
    return Error::make(ErrorCode::kImageSize, "decoded image size differs from the declared size");
  }
  const size_t bytes = size_t{image.width_px} * image.height_px * image.channels;
  pixels->assign(px, px + bytes);
  stbi_image_free(px);
  return {};
}

Error encode_png(const uint8_t* pixels, uint32_t width_px, uint32_t height_px, uint32_t channels,
                 std::vector<uint8_t>* out) {
  if (out == nullptr || pixels == nullptr) return Error::make(ErrorCode::kInvalidArgument, "null pointer");
  out->clear();
  if (channels < 1 || channels > 4) return Error::make(ErrorCode::kInvalidArgument, "channels must be 1..4");
  if (width_px == 0 || height_px == 0) return Error::make(ErrorCode::kInvalidArgument, "image size is zero");
  if (width_px > kMaxImageDimensionPx || height_px > kMaxImageDimensionPx ||
      uint64_t{width_px} * height_px > kMaxImagePixels)
    return Error::make(ErrorCode::kLimitExceeded, "image size beyond the limit");
  const int stride = static_cast<int>(width_px * channels);
  if (!stbi_write_png_to_func(append_bytes, out, static_cast<int>(width_px), static_cast<int>(height_px),
                              static_cast<int>(channels), pixels, stride)) {
    out->clear();
    return Error::make(ErrorCode::kInternal, "PNG encoding failed");
  }
  return {};
}

}  // namespace facet::format
