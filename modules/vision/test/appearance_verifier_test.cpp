#include "skytrack/vision/appearance_verifier.hpp"

#include <gtest/gtest.h>

#include "small_target_scene.hpp"

namespace skytrack::vision {
namespace {

// The scene of issue 18's failure (small_target_scene.hpp): a plain 12 px target on cloud texture.
small_target::Scene plain_target_scene() {
  small_target::SceneParams p;
  p.target_px = 12;
  p.noise_grey = 0.0;
  return small_target::Scene(p);
}

TEST(AppearanceVerifier, TheTargetMatchesItselfAndTheGroundItLeftDoesNot) {
  const auto scene = plain_target_scene();
  AppearanceVerifier v(KcfParams{});
  const cv::Rect2d start = scene.truth(0);
  v.reset(scene.frame(0), start);
  const auto self = v.similarity(scene.frame(0), start);
  ASSERT_TRUE(self.has_value());
  EXPECT_NEAR(*self, 1.0, 1e-6);
  // Frame 60: the target has moved on; its start box shows the ground it hid, and is no more like
  // the target than the ground around it.
  const int k = 60;
  ASSERT_EQ((scene.truth(k) & start).area(), 0.0);
  const auto ground = v.similarity(scene.frame(k), start);
  ASSERT_TRUE(ground.has_value());
  EXPECT_LT(*ground, 0.3);
  const auto target = v.similarity(scene.frame(k), scene.truth(k));
  ASSERT_TRUE(target.has_value());
  EXPECT_GT(*target, 0.8);
}

TEST(AppearanceVerifier, NoVerdictWhereTheTargetDoesNotStandOutOrIsOffTheImage) {
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(128));
  AppearanceVerifier v(KcfParams{});
  v.reset(flat, {40, 40, 12, 12});
  EXPECT_FALSE(v.similarity(flat, {40, 40, 12, 12}).has_value());  // as the surroundings: no contrast
  const auto scene = plain_target_scene();
  v.reset(scene.frame(0), scene.truth(0));
  EXPECT_FALSE(v.similarity(scene.frame(0), {-20, -20, 12, 12}).has_value());
}

TEST(AppearanceVerifier, LearnsTowardsTheNewLook) {
  const auto scene = plain_target_scene();
  KcfParams p;
  p.appearance_rate = 0.5;
  AppearanceVerifier v(p);
  v.reset(scene.frame(0), scene.truth(0));
  cv::Mat brighter = scene.frame(0);
  brighter(cv::Rect(scene.truth(0))) += cv::Scalar::all(20);
  const double before = *v.similarity(brighter, scene.truth(0));
  for (int i = 0; i < 4; ++i) v.learn(brighter, scene.truth(0));
  EXPECT_GT(*v.similarity(brighter, scene.truth(0)), before);
}

}  // namespace
}  // namespace skytrack::vision
