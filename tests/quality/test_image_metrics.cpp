// Unit tests of facet-eval's image measures on made-up images (label: unit).
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "facet/eval/image_metrics.h"

namespace {

using namespace facet::eval;

cv::Mat textured(cv::Size size, int seed) {
  cv::Mat img(size, CV_8UC3);
  cv::RNG rng(static_cast<uint64_t>(seed));
  rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(40), cv::Scalar::all(216));
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.2);
  return img;
}

cv::Mat full_mask(cv::Size size) { return cv::Mat(size, CV_8U, cv::Scalar(255)); }

std::array<cv::Point2d, 68> face_landmarks() {
  std::array<cv::Point2d, 68> lm{};
  // Jaw 0-16 on a half ellipse, brows 17-26, nose 27-35, eyes 36-47 roughly, lips 48-67.
  for (int i = 0; i <= 16; ++i) {
    const double a = M_PI * i / 16.0;
    lm[static_cast<size_t>(i)] = {100 - 60 * std::cos(a), 90 + 70 * std::sin(a)};
  }
  for (int i = 17; i <= 26; ++i) lm[static_cast<size_t>(i)] = {50 + (i - 17) * 11.0, 60};
  for (int i = 27; i <= 35; ++i) lm[static_cast<size_t>(i)] = {100, 70 + (i - 27) * 5.0};
  for (int i = 36; i <= 47; ++i) lm[static_cast<size_t>(i)] = {i < 42 ? 75.0 + (i - 36) * 3 : 115.0 + (i - 42) * 3, 75};
  for (int i = 48; i < 60; ++i) {   // outer lips: ellipse 40 px wide, 16 px tall around (100, 130)
    const double a = 2 * M_PI * (i - 48) / 12.0;
    lm[static_cast<size_t>(i)] = {100 - 20 * std::cos(a), 130 + 8 * std::sin(a)};
  }
  for (int i = 60; i < 68; ++i) {
    const double a = 2 * M_PI * (i - 60) / 8.0;
    lm[static_cast<size_t>(i)] = {100 - 14 * std::cos(a), 130 + 3 * std::sin(a)};
  }
  return lm;
}

TEST(MaskedPsnr, IdenticalImagesGiveTheCap) {
  const cv::Mat a = textured({64, 48}, 1);
  EXPECT_DOUBLE_EQ(masked_psnr(a, a, full_mask(a.size())), kMaxPsnrDb);
}

TEST(MaskedPsnr, ConstantErrorGivesTheClosedForm) {
  const cv::Mat a = textured({64, 48}, 2);
  cv::Mat b = a.clone();
  b.forEach<cv::Vec3b>([](cv::Vec3b& p, const int*) {
    for (int c = 0; c < 3; ++c) p[c] = static_cast<uint8_t>(p[c] + 10);   // no overflow: values <= 216
  });
  // MSE = 100 -> 10 log10(65025 / 100) = 28.131 dB.
  EXPECT_NEAR(masked_psnr(a, b, full_mask(a.size())), 10 * std::log10(65025.0 / 100.0), 1e-9);
  EXPECT_NEAR(masked_mse(a, b, full_mask(a.size())), 100.0, 1e-9);
}

TEST(MaskedPsnr, OnlyTheMaskCounts) {
  const cv::Mat a = textured({64, 48}, 3);
  cv::Mat b = a.clone();
  b(cv::Rect(0, 0, 32, 48)).setTo(cv::Scalar(0, 0, 0));   // ruin the left half
  cv::Mat right = cv::Mat::zeros(a.size(), CV_8U);
  right(cv::Rect(32, 0, 32, 48)).setTo(255);
  EXPECT_DOUBLE_EQ(masked_psnr(a, b, right), kMaxPsnrDb);
  cv::Mat left = 255 - right;
  EXPECT_LT(masked_psnr(a, b, left), 10.0);
}

TEST(MaskedPsnr, BadInputGivesNaN) {
  const cv::Mat a = textured({64, 48}, 4);
  EXPECT_TRUE(std::isnan(masked_psnr(a, a, cv::Mat::zeros(a.size(), CV_8U))));
  EXPECT_TRUE(std::isnan(masked_psnr(a, textured({32, 48}, 4), full_mask(a.size()))));
  cv::Mat grey;
  cv::cvtColor(a, grey, cv::COLOR_RGB2GRAY);
  EXPECT_TRUE(std::isnan(masked_psnr(grey, grey, full_mask(a.size()))));
  EXPECT_TRUE(std::isnan(masked_ssim(a, a, cv::Mat::zeros(a.size(), CV_8U))));
}

TEST(MaskedSsim, OneForIdenticalAndFallsWithNoise) {
  const cv::Mat a = textured({96, 72}, 5);
  const cv::Mat m = full_mask(a.size());
  EXPECT_NEAR(masked_ssim(a, a, m), 1.0, 1e-12);
  double previous = 1.0;
  for (double sigma : {2.0, 8.0, 24.0}) {
    cv::Mat noise(a.size(), CV_16SC3);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
    cv::Mat b;
    cv::Mat a16;
    a.convertTo(a16, CV_16SC3);
    cv::Mat sum = a16 + noise;
    sum.convertTo(b, CV_8UC3);
    const double s = masked_ssim(a, b, m);
    EXPECT_LT(s, previous) << "sigma " << sigma;
    EXPECT_GT(s, 0.0);
    previous = s;
  }
  EXPECT_LT(previous, 0.8);
}

TEST(MaskedSsim, StructureMattersMoreThanASmallBrightnessShift) {
  const cv::Mat a = textured({96, 72}, 6);
  const cv::Mat m = full_mask(a.size());
  cv::Mat brighter;
  a.convertTo(brighter, CV_8UC3, 1.0, 5.0);
  cv::Mat blurred;
  cv::GaussianBlur(a, blurred, cv::Size(9, 9), 3.0);
  EXPECT_GT(masked_ssim(a, brighter, m), 0.98);
  EXPECT_LT(masked_ssim(a, blurred, m), masked_ssim(a, brighter, m));
}

TEST(RegionMasks, SquareFollowsThePixelConvention) {
  // Corners (10,10)..(20,20) in asset pixels: pixel centres 10.5 .. 19.5 inside -> about 10 x 10.
  const cv::Mat m = convex_region_mask({40, 40}, {{10, 10}, {20, 10}, {20, 20}, {10, 20}}, 0.0);
  const int n = cv::countNonZero(m);
  EXPECT_GE(n, 100);
  EXPECT_LE(n, 121);
  EXPECT_EQ(m.at<uint8_t>(15, 15), 255);
  EXPECT_EQ(m.at<uint8_t>(25, 25), 0);
  const cv::Mat grown = convex_region_mask({40, 40}, {{10, 10}, {20, 10}, {20, 20}, {10, 20}}, 3.0);
  EXPECT_GT(cv::countNonZero(grown), n + 100);
  EXPECT_EQ(cv::countNonZero(convex_region_mask({40, 40}, {{1, 1}, {2, 2}}, 0.0)), 0);
}

TEST(RegionMasks, MouthAndFace) {
  const auto lm = face_landmarks();
  const cv::Size size(200, 200);
  const cv::Mat mouth = mouth_region_mask(size, lm);
  const cv::Mat face = face_region_mask(size, lm);
  EXPECT_EQ(mouth.at<uint8_t>(130, 100), 255);   // mouth centre
  EXPECT_EQ(mouth.at<uint8_t>(130, 124), 255);   // just beyond the lip corner (grown by 10 px)
  EXPECT_EQ(mouth.at<uint8_t>(75, 100), 0);      // nose
  EXPECT_EQ(face.at<uint8_t>(75, 100), 255);
  EXPECT_EQ(face.at<uint8_t>(10, 10), 0);
  EXPECT_LT(cv::countNonZero(mouth), cv::countNonZero(face));
}

TEST(RegionMasks, CavityIsTheInnerLipPolygonAndEmptyWhenClosed) {
  auto lm = face_landmarks();
  const cv::Size size(200, 200);
  const cv::Mat cavity = cavity_region_mask(size, lm);
  EXPECT_EQ(cavity.at<uint8_t>(130, 100), 255);   // mouth centre
  EXPECT_EQ(cavity.at<uint8_t>(130, 88), 255);    // inside, towards the inner corner at x = 86
  EXPECT_EQ(cavity.at<uint8_t>(130, 84), 0);      // beyond it: the lips
  EXPECT_EQ(cavity.at<uint8_t>(136, 100), 0);     // below the inner contour (y 133): the lower lip
  // An octagon inscribed in the 28 x 6 px ellipse: 2 sqrt(2) 14 3 = 119 px.
  EXPECT_NEAR(cv::countNonZero(cavity), 119, 6);
  for (int i = 60; i < 68; ++i) lm[static_cast<size_t>(i)].y = 130;   // lips closed
  EXPECT_EQ(cv::countNonZero(cavity_region_mask(size, lm)), 0);
  lm = face_landmarks();
  lm[62].y = NAN;   // a landmark missing: no region
  EXPECT_EQ(cv::countNonZero(cavity_region_mask(size, lm)), 0);
}

TEST(MaskedSquaredError, AddsTheMaskedSumAndItsCount) {
  const cv::Size size(20, 10);
  const cv::Mat a(size, CV_8UC3, cv::Scalar(100, 100, 100)), b(size, CV_8UC3, cv::Scalar(103, 96, 100));
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  mask(cv::Rect(0, 0, 5, 2)).setTo(255);   // 10 pixels
  double sum = 1, values = 2;               // it adds to what is there
  masked_squared_error(a, b, mask, &sum, &values);
  EXPECT_NEAR(sum, 1 + 10 * (9 + 16), 1e-9);
  EXPECT_NEAR(values, 2 + 30, 1e-9);
  masked_squared_error(a, b, cv::Mat::zeros(size, CV_8U), &sum, &values);   // empty mask: nothing
  EXPECT_NEAR(values, 32, 1e-9);
}

TEST(Strips, DifferenceAndTiling) {
  const cv::Mat a(10, 10, CV_8UC3, cv::Scalar(100, 100, 100));
  const cv::Mat b(10, 10, CV_8UC3, cv::Scalar(110, 90, 30));
  const cv::Mat d = difference_image(a, b, 4.0);
  EXPECT_EQ(d.at<cv::Vec3b>(0, 0), cv::Vec3b(40, 40, 255));
  const cv::Mat strip = tile_strip({{a, b, a}, {b, a}}, {"truth", "synth"}, {"f0", "f1", "f2"}, {32, 24});
  ASSERT_FALSE(strip.empty());
  EXPECT_EQ(strip.type(), CV_8UC3);
  EXPECT_GT(strip.cols, 3 * 32);
  EXPECT_GT(strip.rows, 2 * 24);
  EXPECT_TRUE(tile_strip({}, {}, {}, {32, 24}).empty());
  cv::Mat mask = cv::Mat::zeros(50, 50, CV_8U);
  mask(cv::Rect(10, 20, 10, 10)).setTo(255);
  EXPECT_EQ(mask_bounds(mask, 0.0), cv::Rect(10, 20, 10, 10));
  EXPECT_EQ(mask_bounds(mask, 0.5), cv::Rect(5, 15, 20, 20));
  EXPECT_EQ(mask_bounds(cv::Mat::zeros(5, 5, CV_8U)).area(), 0);
}

}  // namespace
