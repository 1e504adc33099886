#pragma once
// Kalman-filter predictor of seed 004 (Son et al. 2021), section 3.3: a constant-velocity model of
// the target's box centre with a constant size, state x = [x, y, vx, vy, w, h]^T (eq. 7), measured
// as z = [x, y, w, h]^T (eq. 8), with the matrices A, H, Q, R of eq. 9-12 and the textbook predict
// (eq. 2-3) and correct (eq. 4-6) steps. Time is counted in frames (dt = 1 frame by default), so
// velocities are in pixels per frame.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "skytrack/core/result.hpp"

namespace skytrack::tinydrone {

struct KalmanParams {
  double dt_frames = 1.0;            // time step of A (eq. 9), frames; the tracker sees one frame per step
  double process_noise = 1e-2;       // Q = q * I6, px^2 and (px/frame)^2 per step; seed 004 eq. 11 ("e^-2" read as 1e-2)
  double measurement_noise = 1e-1;   // R = r * I4, px^2; seed 004 eq. 12 ("e^-1" read as 1e-1), see kalman_predictor.cpp for w,h
  double initial_position_var_px2 = 1.0;   // P0 for x, y, w, h at initialisation, px^2; implementation choice
  double initial_velocity_var = 10.0;      // P0 for vx, vy, (px/frame)^2: the first velocity is unknown; implementation choice

  template <class V>
  void visit(V& v) {
    v.field("dt_frames", dt_frames, 1e-3, 1e3);
    v.field("process_noise", process_noise, 1e-9, 1e6);
    v.field("measurement_noise", measurement_noise, 1e-9, 1e6);
    v.field("initial_position_var_px2", initial_position_var_px2, 1e-9, 1e9);
    v.field("initial_velocity_var", initial_velocity_var, 1e-9, 1e9);
  }
};

class KalmanPredictor {
 public:
  using State = Eigen::Matrix<double, 6, 1>;
  using StateCov = Eigen::Matrix<double, 6, 6>;

  explicit KalmanPredictor(const KalmanParams& params = {});

  // Starts at box_px (top-left x, y, width, height) with zero velocity (section 3.3: "initialized on
  // the ROI in the first frame"). Error: a box of non-positive or non-finite size.
  Status init(const cv::Rect2d& box_px);
  // Time update, eq. 2-3 (no control input: B u = 0). Returns the predicted box B_P.
  cv::Rect2d predict();
  // Measurement update with a box, eq. 4-6. Call after predict().
  void correct(const cv::Rect2d& box_px);

  [[nodiscard]] bool initialized() const { return initialized_; }
  [[nodiscard]] cv::Rect2d box() const;  // box of the current state estimate
  [[nodiscard]] cv::Point2d velocity_px_per_frame() const { return {x_(2), x_(3)}; }
  [[nodiscard]] const State& state() const { return x_; }
  [[nodiscard]] const StateCov& covariance() const { return P_; }

 private:
  KalmanParams params_;
  Eigen::Matrix<double, 6, 6> A_;
  Eigen::Matrix<double, 4, 6> H_;
  Eigen::Matrix<double, 6, 6> Q_;
  Eigen::Matrix<double, 4, 4> R_;
  State x_ = State::Zero();
  StateCov P_ = StateCov::Identity();
  bool initialized_ = false;
};

}  // namespace skytrack::tinydrone
