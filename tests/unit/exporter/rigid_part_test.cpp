// Step 8's clean-plate use: the reference's mouth and jaw lifted off the set where other frames
// show the set (rigid_part.h).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "facet/exporter/rigid_part.h"

namespace fe = facet::exporter;

namespace {

const cv::Vec3b kSet(120, 110, 100), kSkin(90, 140, 200);

// A set of one colour with a "head" disc and a "chin" box under it; the chin's bottom at
// `chin_bottom`.
cv::Mat frame(int chin_bottom) {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(kSet[0], kSet[1], kSet[2]));
  cv::circle(img, {80, 50}, 30, cv::Scalar(kSkin[0], kSkin[1], kSkin[2]), cv::FILLED);
  cv::rectangle(img, cv::Point(65, 60), cv::Point(95, chin_bottom), cv::Scalar(kSkin[0], kSkin[1], kSkin[2]), cv::FILLED);
  return img;
}

}  // namespace

TEST(CleanPlate, SubjectMaskIsWhereTheFrameDiffersFromThePlate) {
  const cv::Mat plate(120, 160, CV_8UC3, cv::Scalar(kSet[0], kSet[1], kSet[2]));
  cv::Mat f = frame(100);
  // Noise below the threshold on the set stays set.
  f.at<cv::Vec3b>(5, 5) = kSet + cv::Vec3b(10, 0, 0);
  const cv::Mat m = fe::subject_mask(f, plate);
  ASSERT_EQ(m.size(), f.size());
  EXPECT_EQ(m.at<uint8_t>(50, 80), 255);
  EXPECT_EQ(m.at<uint8_t>(95, 80), 255);
  EXPECT_EQ(m.at<uint8_t>(5, 5), 0);
  EXPECT_EQ(m.at<uint8_t>(110, 10), 0);
  EXPECT_TRUE(fe::subject_mask(f, cv::Mat()).empty());
}

// The reference's chin reaches y = 100; in most other frames it reaches only y = 80, so the set
// shows at y 81-100 there. The mesh covers the chin box: those of its pixels become the plate;
// the chin the others share, the head disc outside the mesh, and the rest stay.
TEST(CleanPlate, MeshPixelsThatOtherFramesLeaveToTheSetTakeThePlate) {
  const cv::Mat plate(120, 160, CV_8UC3, cv::Scalar(kSet[0], kSet[1], kSet[2]));
  const cv::Mat ref = frame(100);
  const std::vector<cv::Point2d> mesh = {{65.5, 60.5}, {95.5, 60.5}, {95.5, 100.5}, {65.5, 100.5}};
  const std::vector<std::array<uint32_t, 3>> tris = {{0, 1, 2}, {0, 2, 3}};
  std::vector<cv::Mat> others;
  for (int k = 0; k < 3; ++k) others.push_back(fe::subject_mask(frame(80), plate));
  others.push_back(fe::subject_mask(frame(100), plate));   // one frame as open as the reference
  cv::Mat out;
  const int n = fe::lift_mouth_off_the_set(ref, plate, mesh, tris, others, 0.25, &out);
  ASSERT_EQ(out.size(), ref.size());
  EXPECT_EQ(out.at<cv::Vec3b>(95, 80), kSet);    // the lowered chin: set in 3 of 4 others
  EXPECT_EQ(out.at<cv::Vec3b>(70, 80), kSkin);   // the chin all frames share
  EXPECT_EQ(out.at<cv::Vec3b>(40, 80), kSkin);   // the head, outside the mesh
  EXPECT_EQ(out.at<cv::Vec3b>(110, 80), kSet);   // the set stays the set
  // Rows 81..100 (the morphology rounds the box's corners by a pixel or two), 31 columns.
  EXPECT_GT(n, 18 * 31);
  EXPECT_LT(n, 21 * 31);
  cv::Mat diff;
  cv::absdiff(out, ref, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(diff), n);
  // Asked for the set in every other frame (share 1): the one open frame keeps the chin (only the
  // box's corners, which the opening rounds off in every mask, change).
  EXPECT_LE(fe::lift_mouth_off_the_set(ref, plate, mesh, tris, others, 1.0, &out), 8);
  EXPECT_EQ(out.at<cv::Vec3b>(95, 80), kSkin);
  // No plate of the frame's size: nothing changes.
  EXPECT_EQ(fe::lift_mouth_off_the_set(ref, cv::Mat(10, 10, CV_8UC3), mesh, tris, others, 0.25, &out), 0);
  cv::absdiff(out, ref, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(diff), 0);
}
