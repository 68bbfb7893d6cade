// A contact sheet: a few frames of a clip, evenly spaced in time, shrunk and laid out on a grid,
// so one PNG shows what a video does.
//
//   facet::samples::ContactSheet sheet(640, 480, frame_count);
//   for (uint32_t f = 0; f < frame_count; ++f) { ...; sheet.offer(f, rgb.data()); }
//   std::vector<uint8_t> png;
//   sheet.encode_png(&png);
//
// Not thread-safe: offer() from one thread.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace facet::samples {

class ContactSheet {
 public:
  // Frames of width x height (RGB); frame_count frames in the clip; at most `tiles` of them shown
  // (4 per row); each tile at most max_tile_width_px wide (never enlarged).
  ContactSheet(uint32_t width_px, uint32_t height_px, uint32_t frame_count, uint32_t tiles = 8,
               uint32_t max_tile_width_px = 240);

  // Copies frame `index` into its tile if it is one of the chosen frames; otherwise does nothing.
  void offer(uint32_t index, const uint8_t* rgb);
  // The sheet as PNG (tiles not offered stay dark grey).
  bool encode_png(std::vector<uint8_t>* out, std::string* problem) const;

  uint32_t width_px() const { return sheet_w_; }
  uint32_t height_px() const { return sheet_h_; }

 private:
  uint32_t frame_w_, frame_h_, tile_w_, tile_h_, columns_, sheet_w_, sheet_h_;
  static constexpr uint32_t kGapPx = 4;
  std::vector<uint32_t> chosen_;   // frame index of each tile
  std::vector<uint8_t> pixels_;
};

}  // namespace facet::samples
