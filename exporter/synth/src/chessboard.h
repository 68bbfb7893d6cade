// Internal: calibration chessboard renders of the synthetic subject's two cameras — a planar board
// with inner_cols x inner_rows inner corners and a white margin, ray-traced per pixel with 3 x 3
// supersampling (exact geometry, anti-aliased edges), seen at `poses` board poses by both views.
#pragma once

#include <cstdint>
#include <vector>

#include "vec3.h"

namespace facet::exporter::synth {

struct BoardPose {
  Mat3 R;        // board axes in world space (columns: along the rows, down the columns, normal)
  Vec3 origin;   // world position of the board's first inner corner
};

constexpr int kBoardInnerCols = 9;
constexpr int kBoardInnerRows = 6;
constexpr double kBoardSquare_m = 0.025;

// Deterministic poses between the two views (facing a direction between them).
std::vector<BoardPose> board_poses(uint32_t count, double yaw_between_deg, uint64_t seed);

// Renders one board pose into an 8-bit BGR image (width * height * 3).
void render_board(const PinholeCamera& camera, const BoardPose& pose, std::vector<uint8_t>* bgr);

}  // namespace facet::exporter::synth
