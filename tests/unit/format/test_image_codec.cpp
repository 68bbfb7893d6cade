// decode_image / encode_png / probe_image.
#include <gtest/gtest.h>

#include "facet/format/image_codec.h"

namespace facet::format {
namespace {

std::vector<uint8_t> gradient(uint32_t w, uint32_t h, uint32_t c) {
  std::vector<uint8_t> px(size_t{w} * h * c);
  for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<uint8_t>((i * 7) ^ (i >> 5));
  return px;
}

Image png_image(uint32_t w, uint32_t h, uint32_t c) {
  Image im;
  im.mime_type = "image/png";
  im.width_px = w;
  im.height_px = h;
  im.channels = c;
  const auto px = gradient(w, h, c);
  EXPECT_TRUE(encode_png(px.data(), w, h, c, &im.encoded).ok());
  return im;
}

TEST(ImageCodec, PngRoundTripIsLosslessForEveryChannelCount) {
  for (uint32_t c = 1; c <= 4; ++c) {
    const Image im = png_image(37, 23, c);
    std::vector<uint8_t> px;
    ASSERT_TRUE(decode_image(im, &px).ok());
    EXPECT_EQ(px, gradient(37, 23, c)) << c << " channels";
  }
}

TEST(ImageCodec, EncodingIsDeterministic) {
  const auto px = gradient(64, 48, 3);
  std::vector<uint8_t> a, b;
  ASSERT_TRUE(encode_png(px.data(), 64, 48, 3, &a).ok());
  ASSERT_TRUE(encode_png(px.data(), 64, 48, 3, &b).ok());
  EXPECT_EQ(a, b);
}

TEST(ImageCodec, ProbeReadsTheHeader) {
  const Image im = png_image(40, 30, 3);
  uint32_t w = 0, h = 0, c = 0;
  ASSERT_TRUE(probe_image(im.encoded.data(), im.encoded.size(), &w, &h, &c).ok());
  EXPECT_EQ(w, 40u);
  EXPECT_EQ(h, 30u);
  EXPECT_EQ(c, 3u);
}

TEST(ImageCodec, DeclaredSizeMustMatch) {
  Image im = png_image(40, 30, 3);
  im.width_px = 41;
  std::vector<uint8_t> px;
  const Error e = decode_image(im, &px);
  EXPECT_EQ(e.code, ErrorCode::kImageSize);
  EXPECT_NE(e.message.find("40x30"), std::string::npos) << e.message;
  EXPECT_TRUE(px.empty());
}

TEST(ImageCodec, ConvertsToTheDeclaredChannelCount) {
  Image im = png_image(8, 8, 3);
  im.channels = 1;
  std::vector<uint8_t> px;
  ASSERT_TRUE(decode_image(im, &px).ok());
  EXPECT_EQ(px.size(), 64u);
}

TEST(ImageCodec, RejectsBadInput) {
  Image im = png_image(8, 8, 3);
  std::vector<uint8_t> px;
  Image bad = im;
  bad.mime_type = "image/webp";
  EXPECT_EQ(decode_image(bad, &px).code, ErrorCode::kInvalidArgument);
  bad = im;
  bad.mime_type = "image/jpeg";
  EXPECT_EQ(decode_image(bad, &px).code, ErrorCode::kImageDecode);
  bad = im;
  bad.encoded.resize(bad.encoded.size() / 2);  // truncated IDAT
  EXPECT_EQ(decode_image(bad, &px).code, ErrorCode::kImageDecode);
  bad = im;
  bad.encoded[1] = 'X';  // broken signature
  EXPECT_EQ(decode_image(bad, &px).code, ErrorCode::kImageDecode);
  bad = im;
  bad.channels = 5;
  EXPECT_EQ(decode_image(bad, &px).code, ErrorCode::kInvalidArgument);
  bad = im;
  bad.width_px = bad.height_px = 100000;
  EXPECT_EQ(decode_image(bad, &px).code, ErrorCode::kLimitExceeded);
  // A header claiming a huge image is refused before allocating (declared size differs).
  bad = im;
  bad.encoded[16] = 0x7F;  // IHDR width high byte
  EXPECT_NE(decode_image(bad, &px).code, ErrorCode::kOk);
  EXPECT_TRUE(px.empty());
}

TEST(ImageCodec, EncodeRejectsBadArguments) {
  std::vector<uint8_t> out;
  const auto px = gradient(4, 4, 3);
  EXPECT_EQ(encode_png(px.data(), 0, 4, 3, &out).code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_png(px.data(), 4, 4, 0, &out).code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_png(nullptr, 4, 4, 3, &out).code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_png(px.data(), 20000, 4, 3, &out).code, ErrorCode::kLimitExceeded);
}

}  // namespace
}  // namespace facet::format

namespace facet::format {
namespace {

// stb quotes an unknown PNG chunk's type bytes in its message; the message must stay printable
// ASCII (it goes into JSON reports). Found by fuzz_read_glb (regressions/report_json_invalid_utf8.glb).
TEST(ImageCodec, FailureMessagesArePrintable) {
  std::vector<uint8_t> px(4 * 3 * 3, 100), png;
  ASSERT_TRUE(encode_png(px.data(), 4, 3, 3, &png).ok());
  // The first chunk after IHDR (at 8 + 25 = 33) gets a type of non-text bytes, upper-case first
  // letter so that stb treats it as critical.
  png[37] = 'T', png[38] = 0x15, png[39] = 0xF0, png[40] = 0x0A;
  Image im;
  im.mime_type = "image/png";
  im.width_px = 4;
  im.height_px = 3;
  im.channels = 3;
  im.encoded = png;
  std::vector<uint8_t> out;
  const Error e = decode_image(im, &out);
  ASSERT_EQ(e.code, ErrorCode::kImageDecode) << e.to_string();
  for (char c : e.message) EXPECT_TRUE(c >= 0x20 && c <= 0x7E) << "byte " << static_cast<int>(static_cast<unsigned char>(c)) << " in " << e.message;
}

}  // namespace
}  // namespace facet::format
