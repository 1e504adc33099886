#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>

#include "skytrack/tinydrone/kalman_predictor.hpp"

namespace skytrack::tinydrone {
namespace {

cv::Rect2d box_at(double cx, double cy, double w, double h) { return {cx - 0.5 * w, cy - 0.5 * h, w, h}; }

TEST(KalmanPredictor, RejectsBoxesWithoutSize) {
  KalmanPredictor kf;
  EXPECT_FALSE(kf.init({0, 0, 0, 5}).ok());
  EXPECT_FALSE(kf.init({0, 0, 5, -1}).ok());
  EXPECT_FALSE(kf.init({0, 0, std::nan(""), 5}).ok());
  EXPECT_FALSE(kf.initialized());
  EXPECT_TRUE(kf.init({0, 0, 5, 5}).ok());
  EXPECT_TRUE(kf.initialized());
}

TEST(KalmanPredictor, PredictAppliesEquation9) {
  KalmanParams p;
  p.dt_frames = 2.0;
  KalmanPredictor kf(p);
  ASSERT_TRUE(kf.init(box_at(10, 20, 6, 4)).ok());
  // At rest after init: the prediction keeps the box.
  const cv::Rect2d b = kf.predict();
  EXPECT_DOUBLE_EQ(b.x + 0.5 * b.width, 10.0);
  EXPECT_DOUBLE_EQ(b.y + 0.5 * b.height, 20.0);
  EXPECT_DOUBLE_EQ(b.width, 6.0);
  // Covariance: P = A P0 A^T + Q, so var(x) = P0_xx + dt^2 P0_vv + q.
  EXPECT_NEAR(kf.covariance()(0, 0), p.initial_position_var_px2 + 4.0 * p.initial_velocity_var + p.process_noise, 1e-12);
  EXPECT_NEAR(kf.covariance()(0, 2), 2.0 * p.initial_velocity_var, 1e-12);
  EXPECT_NEAR(kf.covariance()(4, 4), p.initial_position_var_px2 + p.process_noise, 1e-12);
}

TEST(KalmanPredictor, LearnsConstantVelocityAndCarriesTheBoxThroughATenFrameDropout) {
  KalmanPredictor kf;
  const double vx = 2.5, vy = -1.2;
  ASSERT_TRUE(kf.init(box_at(100, 80, 12, 9)).ok());
  int k = 1;
  for (; k <= 40; ++k) {
    kf.predict();
    kf.correct(box_at(100 + vx * k, 80 + vy * k, 12, 9));
  }
  EXPECT_NEAR(kf.velocity_px_per_frame().x, vx, 0.05);
  EXPECT_NEAR(kf.velocity_px_per_frame().y, vy, 0.05);
  // Ten frames without a measurement: the prediction alone stays on the target.
  for (int gap = 0; gap < 10; ++gap, ++k) {
    const cv::Rect2d b = kf.predict();
    EXPECT_NEAR(b.x + 0.5 * b.width, 100 + vx * k, 0.5) << "dropout frame " << gap;
    EXPECT_NEAR(b.y + 0.5 * b.height, 80 + vy * k, 0.5) << "dropout frame " << gap;
    EXPECT_NEAR(b.width, 12.0, 1e-6);
    EXPECT_NEAR(b.height, 9.0, 1e-6);
  }
}

TEST(KalmanPredictor, SmoothsTheSizeInsteadOfCopyingIt) {
  // Our reading of eq. 12 (R = r I4): a width measurement is noisy, so a jump is followed only partly.
  KalmanPredictor kf;
  ASSERT_TRUE(kf.init(box_at(50, 50, 10, 10)).ok());
  for (int k = 0; k < 30; ++k) {
    kf.predict();
    kf.correct(box_at(50, 50, 10, 10));
  }
  kf.predict();
  kf.correct(box_at(50, 50, 20, 10));
  EXPECT_GT(kf.box().width, 10.0);
  EXPECT_LT(kf.box().width, 19.0);
  EXPECT_NEAR(kf.box().height, 10.0, 1e-9);
  // The covariance stays symmetric positive definite.
  const auto P = kf.covariance();
  EXPECT_LT((P - P.transpose()).norm(), 1e-12);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(P);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

}  // namespace
}  // namespace skytrack::tinydrone
