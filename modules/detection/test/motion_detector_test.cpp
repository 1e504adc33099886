#include "skytrack/detection/motion_detector.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <tuple>

#include "skytrack/core/params.hpp"
#include "skytrack/core/random.hpp"

namespace skytrack::detection {
namespace {

// Smooth random texture in [0, 255] (seeded), like ground seen from above.
cv::Mat texture(cv::Size size, uint64_t seed, double blur_sigma, double contrast) {
  Rng rng(seed, "texture");
  cv::Mat noise(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) noise.at<float>(y, x) = float(rng.normal());
  cv::GaussianBlur(noise, noise, cv::Size(), blur_sigma);
  cv::Scalar mean, stddev;
  cv::meanStdDev(noise, mean, stddev);
  cv::Mat out;
  noise.convertTo(out, CV_8U, contrast / stddev[0], 128.0 - contrast * mean[0] / stddev[0]);
  return out;
}

// A frame of the scene: the background seen by a camera rotated by angle_deg about the background's
// centre and shifted by (tx, ty), with a textured square object pasted at object_tl (frame pixels).
struct Scene {
  cv::Mat background = texture({900, 700}, 1, 2.0, 40.0);
  cv::Mat object = texture({24, 24}, 2, 1.0, 70.0);
  cv::Size frame_size{640, 480};

  cv::Mat frame(double angle_deg, double tx, double ty, cv::Point object_tl, int channels = 1) const {
    const cv::Point2f centre(background.cols / 2.0f, background.rows / 2.0f);
    cv::Mat M = cv::getRotationMatrix2D(centre, angle_deg, 1.0);
    // Frame pixel (0,0) shows background pixel (centre - frame/2) before rotation.
    M.at<double>(0, 2) += tx - (centre.x - frame_size.width / 2.0);
    M.at<double>(1, 2) += ty - (centre.y - frame_size.height / 2.0);
    cv::Mat f;
    cv::warpAffine(background, f, M, frame_size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    object.copyTo(f(cv::Rect(object_tl, object.size())));
    if (channels == 3) cv::cvtColor(f, f, cv::COLOR_GRAY2BGR);
    return f;
  }
};

bool near_object(const Blob& b, const cv::Rect2d& a, const cv::Rect2d& c) {
  const cv::Rect2d both = a | c;
  return (b.box_px & both).area() > 0.0;
}

void expect_object_only(const MotionDetection& det, const cv::Rect2d& before, const cv::Rect2d& after, double object_area) {
  ASSERT_FALSE(det.blobs.empty());
  bool found = false;
  for (const auto& b : det.blobs) {
    if (near_object(b, before, after)) {
      found = found || b.area_px > 0.2 * object_area;
    } else {
      EXPECT_LT(b.area_px, 0.1 * object_area) << "background blob at " << b.centroid_px;
    }
  }
  EXPECT_TRUE(found) << "no blob on the moving object";
  // The largest blob is the object, and its centroid lies between its two positions.
  const auto& top = det.blobs.front();
  EXPECT_TRUE(near_object(top, before, after));
  const cv::Rect2d both = before | after;
  EXPECT_TRUE(both.contains(top.centroid_px)) << top.centroid_px;
}

TEST(MotionDetector, FirstFrameHasNoBlobs) {
  Scene scene;
  MotionDetector det;
  auto r = det.detect(scene.frame(0, 0, 0, {100, 100}));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->blobs.empty());
  EXPECT_TRUE(det.has_previous());
}

TEST(MotionDetector, StaticSceneHasNoBlobs) {
  Scene scene;
  MotionDetector det;
  ASSERT_TRUE(det.remember(scene.frame(0, 0, 0, {100, 100})).ok());
  auto r = det.detect(scene.frame(0, 0, 0, {100, 100}));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->blobs.empty());
}

TEST(MotionDetector, FindsObjectOverTranslatedBackground) {
  Scene scene;
  MotionDetector det;
  const cv::Point a(300, 200), b(311, 206);
  ASSERT_TRUE(det.remember(scene.frame(0, 0, 0, a)).ok());
  auto r = det.detect(scene.frame(0, 7.0, -4.0, b));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->model, MotionModel::kHomography);
  // The background moved by (7, -4): H_cur_prev must say so.
  EXPECT_NEAR(r->H_cur_prev(0, 2), 7.0, 0.3);
  EXPECT_NEAR(r->H_cur_prev(1, 2), -4.0, 0.3);
  expect_object_only(*r, cv::Rect2d(a, scene.object.size()), cv::Rect2d(b, scene.object.size()), scene.object.size().area());
}

TEST(MotionDetector, FindsObjectOverRotatedAndTranslatedBackground) {
  Scene scene;
  MotionDetector det;
  const cv::Point a(420, 120), b(410, 128);
  ASSERT_TRUE(det.remember(scene.frame(0, 0, 0, a, 3)).ok());
  auto r = det.detect(scene.frame(2.0, -5.0, 3.0, b, 3));  // BGR frames too
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->model, MotionModel::kHomography);
  expect_object_only(*r, cv::Rect2d(a, scene.object.size()), cv::Rect2d(b, scene.object.size()), scene.object.size().area());
}

TEST(MotionDetector, FindsObjectWithTheMotionEstimatedOnHalvedFrames) {
  Scene scene;
  MotionDetectorParams p;
  p.motion_octaves = 1;
  {
    MotionDetector det(p);
    const cv::Point a(300, 200), b(311, 206);
    ASSERT_TRUE(det.remember(scene.frame(0, 0, 0, a)).ok());
    auto r = det.detect(scene.frame(0, 7.0, -4.0, b));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->model, MotionModel::kHomography);
    EXPECT_NEAR(r->H_cur_prev(0, 2), 7.0, 0.3);  // in working pixels, as with octaves = 0
    EXPECT_NEAR(r->H_cur_prev(1, 2), -4.0, 0.3);
    expect_object_only(*r, cv::Rect2d(a, scene.object.size()), cv::Rect2d(b, scene.object.size()), scene.object.size().area());
  }
  {
    MotionDetector det(p);
    const cv::Point a(420, 120), b(410, 128);
    ASSERT_TRUE(det.remember(scene.frame(0, 0, 0, a, 3)).ok());
    auto r = det.detect(scene.frame(2.0, -5.0, 3.0, b, 3));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->model, MotionModel::kHomography);
    expect_object_only(*r, cv::Rect2d(a, scene.object.size()), cv::Rect2d(b, scene.object.size()), scene.object.size().area());
  }
}

class ConsecutiveDetections : public ::testing::TestWithParam<int> {};

TEST_P(ConsecutiveDetections, GiveWhatAFreshDetectorGives) {
  // detect() reuses the previous frame's pyramid (and halved frame) from its last call; remember() in
  // between drops them.
  Scene scene;
  MotionDetectorParams params;
  params.motion_octaves = GetParam();
  const cv::Mat f0 = scene.frame(0, 0, 0, {300, 200}), f1 = scene.frame(0.5, 3.0, -2.0, {306, 203});
  const cv::Mat f2 = scene.frame(1.0, 6.0, -4.0, {312, 206}), f3 = scene.frame(1.5, 9.0, -6.0, {318, 209});
  MotionDetector chained(params);
  ASSERT_TRUE(chained.detect(f0).ok());
  ASSERT_TRUE(chained.detect(f1).ok());
  auto a2 = chained.detect(f2);
  ASSERT_TRUE(chained.remember(f2).ok());
  auto a3 = chained.detect(f3);
  for (auto [prev, cur, got] : {std::tuple{&f1, &f2, &a2}, std::tuple{&f2, &f3, &a3}}) {
    MotionDetector fresh(params);
    ASSERT_TRUE(fresh.remember(*prev).ok());
    auto want = fresh.detect(*cur);
    ASSERT_TRUE(got->ok() && want.ok());
    EXPECT_EQ((*got)->model, want->model);
    EXPECT_EQ((*got)->inliers, want->inliers);
    EXPECT_EQ(cv::norm(cv::Mat((*got)->H_cur_prev), cv::Mat(want->H_cur_prev), cv::NORM_INF), 0.0);
    ASSERT_EQ((*got)->blobs.size(), want->blobs.size());
    for (std::size_t i = 0; i < want->blobs.size(); ++i) EXPECT_EQ((*got)->blobs[i].centroid_px, want->blobs[i].centroid_px);
  }
}

INSTANTIATE_TEST_SUITE_P(MotionDetector, ConsecutiveDetections, ::testing::Values(0, 1));

class LibraryPath : public ::testing::TestWithParam<int> {};

TEST_P(LibraryPath, GivesWhatOurPathGives) {
  // use_opencv_components: OpenCV's function instead of ours, the same detection.
  Scene scene;
  MotionDetectorParams ours, library;
  ours.motion_octaves = library.motion_octaves = GetParam();
  library.use_opencv_components = true;
  const cv::Mat f0 = scene.frame(0, 0, 0, {420, 120}, 3), f1 = scene.frame(2.0, -5.0, 3.0, {410, 128}, 3);
  MotionDetector a(ours), b(library);
  ASSERT_TRUE(a.remember(f0).ok() && b.remember(f0).ok());
  auto want = a.detect(f1), got = b.detect(f1);
  ASSERT_TRUE(want.ok() && got.ok());
  EXPECT_EQ(got->model, want->model);
  EXPECT_EQ(got->inliers, want->inliers);
  EXPECT_EQ(got->tracked_features, want->tracked_features);
  EXPECT_EQ(cv::norm(cv::Mat(got->H_cur_prev), cv::Mat(want->H_cur_prev), cv::NORM_INF), 0.0);
  ASSERT_EQ(got->blobs.size(), want->blobs.size());
  ASSERT_FALSE(want->blobs.empty());
  for (std::size_t i = 0; i < want->blobs.size(); ++i) {
    EXPECT_EQ(got->blobs[i].centroid_px, want->blobs[i].centroid_px);
    EXPECT_EQ(got->blobs[i].box_px, want->blobs[i].box_px);
    EXPECT_EQ(got->blobs[i].area_px, want->blobs[i].area_px);
  }
}

INSTANTIATE_TEST_SUITE_P(MotionDetector, LibraryPath, ::testing::Values(0, 1));

TEST(MotionDetector, RememberKeepsItsOwnCopyOfTheFrame) {
  // remember() converts lazily; a caller that reuses its frame buffer must not change what it remembered.
  Scene scene;
  const cv::Point a(300, 200), b(311, 206);
  const cv::Mat f0 = scene.frame(0, 0, 0, a), f1 = scene.frame(0, 7.0, -4.0, b);
  MotionDetector reused, reference;
  cv::Mat buffer = f0.clone();
  ASSERT_TRUE(reused.remember(buffer).ok());
  EXPECT_TRUE(reused.has_previous());
  f1.copyTo(buffer);  // the caller's next frame, in the same buffer
  ASSERT_TRUE(reference.remember(f0).ok());
  auto got = reused.detect(buffer), want = reference.detect(f1);
  ASSERT_TRUE(got.ok() && want.ok());
  ASSERT_FALSE(want->blobs.empty());
  ASSERT_EQ(got->blobs.size(), want->blobs.size());
  EXPECT_EQ(got->blobs.front().centroid_px, want->blobs.front().centroid_px);
  EXPECT_FALSE(reused.remember(cv::Mat()).ok());
  EXPECT_FALSE(reused.remember(cv::Mat(10, 10, CV_16U)).ok());
}

TEST(MotionDetector, WithoutCompensationTheBackgroundMoves) {
  // The reason for compensating: the same frames differenced directly light up the whole background.
  Scene scene;
  MotionDetectorParams p;
  p.compensate_motion = false;
  p.max_blob_area_fraction = 1.0;
  p.noise_threshold_factor = 0.0;  // plain fixed threshold, as in seed 000
  MotionDetector det(p);
  ASSERT_TRUE(det.remember(scene.frame(0, 0, 0, {300, 200})).ok());
  auto r = det.detect(scene.frame(0, 7.0, -4.0, {311, 206}));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->model, MotionModel::kIdentity);
  double area = 0.0;
  for (const auto& b : r->blobs) area += b.area_px;
  EXPECT_GT(area, 20.0 * scene.object.size().area());
}

TEST(MotionDetector, ReportsFullResolutionPixelsWhenDownscaling) {
  Scene scene;
  scene.frame_size = {1280, 640};
  scene.background = texture({1500, 900}, 3, 3.0, 40.0);
  scene.object = texture({40, 40}, 4, 1.5, 70.0);
  MotionDetectorParams p;
  p.max_working_width_px = 320;  // 4x smaller
  MotionDetector det(p);
  const cv::Point a(900, 400), b(920, 410);
  ASSERT_TRUE(det.remember(scene.frame(0, 0, 0, a)).ok());
  auto r = det.detect(scene.frame(0, 12.0, 8.0, b));
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->H_cur_prev(0, 2), 12.0, 1.0);
  EXPECT_NEAR(r->H_cur_prev(1, 2), 8.0, 1.0);
  expect_object_only(*r, cv::Rect2d(a, scene.object.size()), cv::Rect2d(b, scene.object.size()), scene.object.size().area());
}

TEST(MotionDetector, BlankSceneFallsBackToPlainDifference) {
  cv::Mat f0(240, 320, CV_8U, cv::Scalar(90)), f1 = f0.clone();
  cv::rectangle(f0, cv::Rect(50, 60, 12, 10), cv::Scalar(200), cv::FILLED);
  cv::rectangle(f1, cv::Rect(56, 60, 12, 10), cv::Scalar(200), cv::FILLED);
  MotionDetector det;
  ASSERT_TRUE(det.remember(f0).ok());
  auto r = det.detect(f1);
  ASSERT_TRUE(r.ok());
  EXPECT_NE(r->model, MotionModel::kHomography) << r->tracked_features << " " << r->inliers;
  ASSERT_FALSE(r->blobs.empty());
  EXPECT_TRUE(cv::Rect2d(50, 60, 18, 10).contains(r->blobs.front().centroid_px));
}

TEST(MotionDetector, FrameSizeChangeRestarts) {
  Scene scene;
  MotionDetector det;
  ASSERT_TRUE(det.remember(scene.frame(0, 0, 0, {100, 100})).ok());
  cv::Mat other(100, 100, CV_8U, cv::Scalar(0));
  auto r = det.detect(other);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->blobs.empty());
}

TEST(MotionDetector, RejectsBadFrames) {
  MotionDetector det;
  auto r = det.detect(cv::Mat());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("empty"), std::string::npos);
  auto r2 = det.detect(cv::Mat(10, 10, CV_32F, cv::Scalar(0)));
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find("8-bit"), std::string::npos);
  EXPECT_FALSE(det.remember(cv::Mat(10, 10, CV_8UC4)).ok());
}

TEST(MotionDetector, ParamsLoadAndValidate) {
  auto p = load_params<MotionDetectorParams>(YAML::Load("{diff_threshold: 30, max_working_width_px: 320}"), "test");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->diff_threshold, 30.0);
  EXPECT_EQ(p->max_working_width_px, 320);
  EXPECT_FALSE(load_params<MotionDetectorParams>(YAML::Load("{diff_threshold: 0}"), "test").ok());
  auto lib = load_params<MotionDetectorParams>(YAML::Load("{use_opencv_components: true}"), "test");
  ASSERT_TRUE(lib.ok()) << lib.error().message;
  EXPECT_TRUE(lib->use_opencv_components);
  EXPECT_FALSE(MotionDetectorParams{}.use_opencv_components);
  EXPECT_FALSE(load_params<MotionDetectorParams>(YAML::Load("{no_such_key: 1}"), "test").ok());
  EXPECT_TRUE(MotionDetector::validate({}).ok());
  MotionDetectorParams bad;
  bad.lk_window_px = 20;
  EXPECT_FALSE(MotionDetector::validate(bad).ok());
  bad = {};
  bad.min_similarity_inliers = bad.min_homography_inliers + 1;
  EXPECT_FALSE(MotionDetector::validate(bad).ok());
}

}  // namespace
}  // namespace skytrack::detection
