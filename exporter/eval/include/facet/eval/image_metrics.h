// facet/eval/image_metrics.h — the image measures of facet-eval (docs/quality.md): PSNR and SSIM
// restricted to a region, the regions themselves (mouth and whole face, from 2-D landmarks), and
// the truth / synthesized / difference strips.
//
//   cv::Mat mouth = mouth_region_mask(truth.size(), true_landmarks_px);
//   double psnr = masked_psnr(truth_rgb, synth_rgb, mouth);   // dB
//   double ssim = masked_ssim(truth_rgb, synth_rgb, mouth);   // [-1, 1]
//
// Images are 8-bit with 3 channels (any channel order, the same for both), masks 8-bit with one
// channel (non-zero = inside). Landmarks follow the asset pixel convention (origin at the top-left
// corner of the top-left pixel, pixel centres at i + 0.5). Thread safety: pure functions.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace facet::eval {

// PSNR of `b` against `a` over the pixels where mask != 0, on all three channels, peak 255:
// 10 log10(255^2 / MSE). Identical images give kMaxPsnrDb (so the value stays finite in JSON).
// Returns NaN when the mask is empty or the sizes/types disagree.
constexpr double kMaxPsnrDb = 100.0;
double masked_psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask);

// Mean squared error per channel value (0-255 scale) over the mask; NaN as above.
double masked_mse(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask);

// SSIM (Wang, Bovik, Sheikh & Simoncelli 2004) of the luma Y = 0.299 R + 0.587 G + 0.114 B (pass
// RGB images), Gaussian window 11 x 11 with sigma 1.5, C1 = (0.01 L)^2, C2 = (0.03 L)^2, L = 255;
// the SSIM map is averaged over the mask pixels. NaN as above.
double masked_ssim(const cv::Mat& a_rgb, const cv::Mat& b_rgb, const cv::Mat& mask);

// Pixel polygon: the convex hull of `points_px` filled (anti-aliasing off), then grown by
// `grow_px` pixels (elliptical dilation); `size` is the image size.
cv::Mat convex_region_mask(cv::Size size, const std::vector<cv::Point2d>& points_px, double grow_px);

// The mouth region of a frame from its 68 iBUG landmarks: the hull of the outer lip contour
// (48-59) grown by a quarter of the mouth width (lip corner 48 to 54), so the lips, the skin
// around them and the inside of the mouth count.
cv::Mat mouth_region_mask(cv::Size size, const std::array<cv::Point2d, 68>& landmarks_px);

// The inside of the mouth: the polygon of the inner lip contour (60-67), filled (empty while the
// lips touch).
cv::Mat cavity_region_mask(cv::Size size, const std::array<cv::Point2d, 68>& landmarks_px);

// Sum of squared differences over all channels of the masked pixels, and how many values (3 per
// pixel) it sums; the two images 8-bit 3-channel, the mask 8-bit, all one size.
void masked_squared_error(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, double* sum, double* values);

// The whole face: the hull of all 68 landmarks (jaw line, brows, eyes, nose, mouth).
cv::Mat face_region_mask(cv::Size size, const std::array<cv::Point2d, 68>& landmarks_px);

// |a - b| per channel, multiplied by `gain` and saturated, as an 8-bit 3-channel image.
cv::Mat difference_image(const cv::Mat& a, const cv::Mat& b, double gain = 4.0);

// Bounding box of the non-zero pixels of `mask`, grown by `margin` of its size and clipped to the
// mask; an empty rectangle for an empty mask.
cv::Rect mask_bounds(const cv::Mat& mask, double margin = 0.1);

// One strip: rows of equally sized 8-bit 3-channel tiles (row r, column c = rows[r][c]), each row
// labelled on the left with row_labels[r] and each column on top with column_labels[c]; tiles are
// resized to tile_size. Empty image if there is no tile.
cv::Mat tile_strip(const std::vector<std::vector<cv::Mat>>& rows,
                   const std::vector<std::string>& row_labels,
                   const std::vector<std::string>& column_labels, cv::Size tile_size);

}  // namespace facet::eval
