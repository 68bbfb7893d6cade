// facet/format/image_codec.h — decode the PNG / JPEG images of an asset and encode PNGs.
//
// Asset images are stored encoded (Image::encoded) together with their declared size. Decoding
// checks the header's size against the declaration BEFORE any pixel buffer is allocated, so a
// hostile file cannot make the reader allocate more than width*height*channels bytes.
//
//   std::vector<uint8_t> px;
//   facet::format::Error err = facet::format::decode_image(asset.views[0].prototypes[0], &px);
//   // px.size() == width_px * height_px * channels, rows top to bottom, sRGB-encoded 8-bit values
//
//   std::vector<uint8_t> png;
//   err = facet::format::encode_png(px.data(), 64, 48, 3, &png);
//
// Thread safe: no shared state.
#pragma once

#include <cstdint>
#include <vector>

#include "facet/format/asset.h"
#include "facet/format/error.h"

namespace facet::format {

// Largest width or height accepted by decode_image and encode_png.
constexpr uint32_t kMaxImageDimensionPx = 16384;
// Largest width * height accepted (keeps one decoded image under 1 GiB).
constexpr uint64_t kMaxImagePixels = 1ull << 28;
// Largest ratio of decoded bytes to encoded bytes accepted (deflate tops out near 1032:1, baseline
// and progressive JPEG below that), plus a constant allowance for tiny images: decode_image refuses
// a file whose declared pixels need more, before allocating them.
constexpr uint64_t kMaxCompressionRatio = 2048;
constexpr uint64_t kCompressionSlackBytes = 1ull << 20;

// Decodes `image.encoded` (PNG or JPEG; `image.mime_type` must say which) to 8-bit pixels with
// exactly `image.channels` channels (1 grey, 3 RGB, 4 RGBA; converted when the file has another
// count). `pixels` receives width_px * height_px * channels bytes, row-major, top row first.
// Errors: kInvalidArgument (bad declaration or mime type), kImageDecode (not decodable),
// kImageSize (the file's size differs from the declared one), kLimitExceeded (too large, or more
// pixels than kMaxCompressionRatio allows for the file's length).
Error decode_image(const Image& image, std::vector<uint8_t>* pixels);

// Reads only the header of a PNG / JPEG: its width, height and channel count in the file.
Error probe_image(const uint8_t* data, size_t size, uint32_t* width_px, uint32_t* height_px,
                  uint32_t* channels);

// Encodes width * height * channels bytes (row-major, top row first, channels 1..4) as PNG.
// Deterministic: the same pixels always give the same bytes. `out` is overwritten.
Error encode_png(const uint8_t* pixels, uint32_t width_px, uint32_t height_px, uint32_t channels,
                 std::vector<uint8_t>* out);

}  // namespace facet::format
