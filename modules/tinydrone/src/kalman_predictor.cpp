#include "skytrack/tinydrone/kalman_predictor.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <string>

namespace skytrack::tinydrone {

KalmanPredictor::KalmanPredictor(const KalmanParams& params) : params_(params) {
  const double dt = params_.dt_frames;
  // Eq. 9: x and y advance by their velocities; velocities, width and height stay.
  A_.setIdentity();
  A_(0, 2) = dt;
  A_(1, 3) = dt;
  // Eq. 10: the measurement picks x, y, width, height out of the state.
  H_.setZero();
  H_(0, 0) = 1.0;
  H_(1, 1) = 1.0;
  H_(2, 4) = 1.0;
  H_(3, 5) = 1.0;
  // Eq. 11: Q = 1e-2 * I6.
  Q_ = params_.process_noise * Eigen::Matrix<double, 6, 6>::Identity();
  // Eq. 12 prints R = 1e-1 * diag(1, 1, 0, 0). Taken literally, the width and height would be
  // measured without noise: R would not be a covariance (it is singular, not positive definite),
  // the gain for w, h would be exactly 1, every jitter of a size estimated from a handful of corner
  // points would pass straight to the output, and the w, h variance would collapse to Q after each
  // correction. A box size is measured at least as noisily as its centre, never exactly, so we read
  // the zeros as a typesetting slip for the identity that the printed x, y block shows
  // (OpenCV's customary setIdentity(measurementNoiseCov, 1e-1)): R = 1e-1 * I4, the same noise on
  // every measured component. It keeps R positive definite and smooths the size like the centre.
  R_ = params_.measurement_noise * Eigen::Matrix<double, 4, 4>::Identity();
}

Status KalmanPredictor::init(const cv::Rect2d& box) {
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.width) || !std::isfinite(box.height) ||
      box.width <= 0.0 || box.height <= 0.0)
    return make_error(ErrorCode::kInvalidArgument, "Kalman predictor: box must have a positive finite size, got " +
                                                       std::to_string(box.width) + "x" + std::to_string(box.height));
  x_ << box.x + 0.5 * box.width, box.y + 0.5 * box.height, 0.0, 0.0, box.width, box.height;
  P_.setZero();
  P_.diagonal() << params_.initial_position_var_px2, params_.initial_position_var_px2, params_.initial_velocity_var,
      params_.initial_velocity_var, params_.initial_position_var_px2, params_.initial_position_var_px2;
  initialized_ = true;
  return {};
}

cv::Rect2d KalmanPredictor::predict() {
  // Eq. 2 (B u = 0) and eq. 3.
  x_ = A_ * x_;
  P_ = A_ * P_ * A_.transpose() + Q_;
  return box();
}

void KalmanPredictor::correct(const cv::Rect2d& box) {
  Eigen::Vector4d z(box.x + 0.5 * box.width, box.y + 0.5 * box.height, box.width, box.height);
  // Eq. 4: K = P H^T (H P H^T + R)^-1, through a Cholesky solve of the symmetric positive definite S.
  const Eigen::Matrix4d S = H_ * P_ * H_.transpose() + R_;
  const Eigen::Matrix<double, 6, 4> PHt = P_ * H_.transpose();
  const Eigen::Matrix<double, 6, 4> K = S.llt().solve(PHt.transpose()).transpose();
  // Eq. 5 and eq. 6.
  x_ += K * (z - H_ * x_);
  P_ = (Eigen::Matrix<double, 6, 6>::Identity() - K * H_) * P_;
  P_ = 0.5 * (P_ + P_.transpose());  // keep it symmetric against rounding
  // The size never goes below one pixel, whatever the measurements did.
  x_(4) = std::max(x_(4), 1.0);
  x_(5) = std::max(x_(5), 1.0);
}

cv::Rect2d KalmanPredictor::box() const {
  return {x_(0) - 0.5 * x_(4), x_(1) - 0.5 * x_(5), x_(4), x_(5)};
}

}  // namespace skytrack::tinydrone
