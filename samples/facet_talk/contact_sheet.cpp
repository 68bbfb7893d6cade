// ContactSheet (contact_sheet.h): box-filtered thumbnails on a grid.
#include "contact_sheet.h"

#include <algorithm>

#include "facet/format/image_codec.h"

namespace facet::samples {

ContactSheet::ContactSheet(uint32_t width_px, uint32_t height_px, uint32_t frame_count, uint32_t tiles,
                           uint32_t max_tile_width_px)
    : frame_w_(width_px), frame_h_(height_px) {
  const uint32_t n = std::max<uint32_t>(1, std::min(tiles, std::max<uint32_t>(frame_count, 1)));
  for (uint32_t s = 0; s < n; ++s) {
    const uint64_t last = frame_count > 0 ? frame_count - 1 : 0;
    chosen_.push_back(n == 1 ? 0 : static_cast<uint32_t>((s * last + (n - 1) / 2) / (n - 1)));
  }
  tile_w_ = std::min(width_px, max_tile_width_px);
  tile_h_ = std::max<uint32_t>(1, static_cast<uint32_t>(uint64_t{height_px} * tile_w_ / std::max<uint32_t>(width_px, 1)));
  columns_ = std::min<uint32_t>(4, n);
  const uint32_t rows = (n + columns_ - 1) / columns_;
  sheet_w_ = columns_ * tile_w_ + (columns_ + 1) * kGapPx;
  sheet_h_ = rows * tile_h_ + (rows + 1) * kGapPx;
  pixels_.assign(size_t{3} * sheet_w_ * sheet_h_, 40);
}

void ContactSheet::offer(uint32_t index, const uint8_t* rgb) {
  for (size_t s = 0; s < chosen_.size(); ++s) {
    if (chosen_[s] != index) continue;
    const uint32_t x0 = kGapPx + static_cast<uint32_t>(s % columns_) * (tile_w_ + kGapPx);
    const uint32_t y0 = kGapPx + static_cast<uint32_t>(s / columns_) * (tile_h_ + kGapPx);
    for (uint32_t ty = 0; ty < tile_h_; ++ty) {
      // Source rows [sy0, sy1) and columns [sx0, sx1) averaged into one tile pixel.
      const uint32_t sy0 = static_cast<uint32_t>(uint64_t{ty} * frame_h_ / tile_h_);
      const uint32_t sy1 = std::max(sy0 + 1, static_cast<uint32_t>(uint64_t{ty + 1} * frame_h_ / tile_h_));
      for (uint32_t tx = 0; tx < tile_w_; ++tx) {
        const uint32_t sx0 = static_cast<uint32_t>(uint64_t{tx} * frame_w_ / tile_w_);
        const uint32_t sx1 = std::max(sx0 + 1, static_cast<uint32_t>(uint64_t{tx + 1} * frame_w_ / tile_w_));
        uint32_t sum[3] = {0, 0, 0};
        for (uint32_t y = sy0; y < sy1; ++y)
          for (uint32_t x = sx0; x < sx1; ++x)
            for (int c = 0; c < 3; ++c) sum[c] += rgb[(size_t{y} * frame_w_ + x) * 3 + static_cast<size_t>(c)];
        const uint32_t count = (sy1 - sy0) * (sx1 - sx0);
        uint8_t* dst = &pixels_[(size_t{y0 + ty} * sheet_w_ + x0 + tx) * 3];
        for (int c = 0; c < 3; ++c) dst[c] = static_cast<uint8_t>((sum[c] + count / 2) / count);
      }
    }
  }
}

bool ContactSheet::encode_png(std::vector<uint8_t>* out, std::string* problem) const {
  const format::Error err = format::encode_png(pixels_.data(), sheet_w_, sheet_h_, 3, out);
  if (!err.ok()) {
    *problem = "contact sheet PNG: " + err.to_string();
    return false;
  }
  return true;
}

}  // namespace facet::samples
