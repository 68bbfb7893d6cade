// Step 2 (normalization): the 4-point homography and the normalized sampler undo a known motion.
#include "facet/exporter/normalization.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace fe = facet::exporter;

namespace {

fe::ViewLandmarks grid_landmarks() {
  fe::ViewLandmarks lm;
  lm.present = true;
  for (int i = 0; i < fe::kLandmarkCount; ++i) {
    lm.points[static_cast<size_t>(i)] = cv::Point2d(200 + 4.0 * (i % 17), 150 + 6.0 * (i / 17));
    lm.visible[static_cast<size_t>(i)] = 1;
  }
  lm.points[36] = {250, 200};
  lm.points[45] = {390, 202};
  lm.points[31] = {300, 280};
  lm.points[35] = {340, 281};
  for (int i = 48; i < 68; ++i)
    lm.points[static_cast<size_t>(i)] = cv::Point2d(290 + 3.0 * (i - 48), 320 + 2.0 * (i % 4));
  return lm;
}

cv::Point2d apply(const cv::Matx33d& H, cv::Point2d p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

}  // namespace

TEST(Normalization, HomographyUndoesKnownMotion) {
  const fe::ViewLandmarks ref = grid_landmarks();
  const cv::Matx33d motion(1.02, 0.03, -6.0, -0.02, 0.99, 4.0, 1e-5, -2e-5, 1.0);
  fe::ViewLandmarks frame = ref;
  for (auto& p : frame.points) p = apply(motion, p);
  cv::Matx33d H;
  ASSERT_TRUE(fe::head_motion_homography(frame, ref, &H).ok());
  for (int id : fe::kNormalizationLandmarks)
    EXPECT_LT(cv::norm(apply(H, frame.points[static_cast<size_t>(id)]) - ref.points[static_cast<size_t>(id)]), 1e-4);
  // The composition is the identity everywhere (8 degrees of freedom fixed by 4 points; float precision inside OpenCV).
  EXPECT_LT(cv::norm(apply(H, apply(motion, {320, 330})) - cv::Point2d(320, 330)), 1e-4);

  frame.visible[36] = 0;
  EXPECT_FALSE(fe::head_motion_homography(frame, ref, &H).ok());
}

TEST(Normalization, MasksAndSamplerSeeTheSameContentAfterMotion) {
  const fe::ViewLandmarks ref = grid_landmarks();
  fe::FaceMasks masks = fe::make_face_masks(ref, {640, 480}, fe::default_landmark_set());
  EXPECT_GT(cv::countNonZero(masks.non_rigid), 1000);
  EXPECT_EQ(cv::countNonZero(masks.non_rigid & masks.rigid), 0);
  EXPECT_TRUE(masks.mouth_box.contains(cv::Point(320, 322)));
  // A textured reference image and the same image moved by a homography.
  cv::Mat img(480, 640, CV_8UC3);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(128 + 100 * std::sin(x * 0.05)),
                                          static_cast<uint8_t>(128 + 100 * std::cos(y * 0.07)),
                                          static_cast<uint8_t>((x + y) % 256));
  const cv::Matx33d motion(1.0, 0.02, 5.0, -0.01, 1.0, -3.0, 0, 0, 1.0);
  // OpenCV warps in index space; the motion is a pure asset-space map, shift it accordingly.
  const cv::Matx33d to_idx(1, 0, -0.5, 0, 1, -0.5, 0, 0, 1), to_asset(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1);
  cv::Mat moved;
  cv::warpPerspective(img, moved, cv::Mat(to_idx * motion * to_asset), img.size(), cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  fe::ViewLandmarks frame = ref;
  for (auto& p : frame.points) p = apply(motion, p);
  cv::Matx33d H;
  ASSERT_TRUE(fe::head_motion_homography(frame, ref, &H).ok());
  fe::NormalizedSampler sampler(masks.mouth_box, {36, 26});
  const cv::Mat a = sampler.sample(img, cv::Matx33d::eye());
  const cv::Mat b = sampler.sample(moved, H);
  ASSERT_EQ(a.size(), cv::Size(36, 26));
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  EXPECT_LT(cv::mean(diff)[0] + cv::mean(diff)[1], 8.0);
  EXPECT_EQ(sampler.grid_mask(masks.non_rigid).size(), cv::Size(36, 26));
}
