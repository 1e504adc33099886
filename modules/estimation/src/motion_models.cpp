#include "skytrack/estimation/motion_models.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"
#include "skytrack/core/geometry.hpp"

namespace skytrack::estimation {

namespace {

// Embeds a per-axis 3x3 block (order x order) into the 6x6 state for both axes.
StateMat embed(const Eigen::Matrix3d& per_axis_n, const Eigen::Matrix3d& per_axis_e) {
  StateMat M = StateMat::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      M(state_index(r, 0), state_index(c, 0)) = per_axis_n(r, c);
      M(state_index(r, 1), state_index(c, 1)) = per_axis_e(r, c);
    }
  return M;
}

}  // namespace

ModelPrediction predict_cv(const StateVec& x, const StateMat& P, double dt, const CvModelParams& params) {
  SKYTRACK_CHECK(dt >= 0.0, "predict_cv needs dt >= 0");
  Eigen::Matrix3d F;
  F << 1, dt, 0,  //
      0, 1, 0,    //
      0, 0, 0;    // the CV model has no acceleration: it is zero after every step
  const Eigen::Vector3d G(0.5 * dt * dt, dt, 0.0);  // eq. 3 noise gain
  const Eigen::Matrix3d Q = G * G.transpose() * (params.accel_sigma_m_s2 * params.accel_sigma_m_s2);
  const StateMat Phi = embed(F, F);
  ModelPrediction out;
  out.x = Phi * x;
  out.P = Phi * P * Phi.transpose() + embed(Q, Q);
  out.P = 0.5 * (out.P + out.P.transpose());
  return out;
}

SingerDiscretization singer_discretization(double alpha, double dt) {
  SKYTRACK_CHECK(alpha > 0.0 && dt >= 0.0, "singer_discretization needs alpha > 0 and dt >= 0");
  Eigen::Matrix3d A;
  A << 0, 1, 0,  //
      0, 0, 1,   //
      0, 0, -alpha;
  const Eigen::Vector3d B_noise(0, 0, 1);
  const Eigen::Vector3d B_mean(0, 0, alpha);
  const double q_c = 2.0 * alpha;  // PSD of w_c for sigma_a = 1

  // Van Loan (1978): exp([[-A, B q B^T], [0, A^T]] dt) = [[., Phi^-1 Q], [0, Phi^T]].
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  M.topLeftCorner<3, 3>() = -A * dt;
  M.topRightCorner<3, 3>() = B_noise * q_c * B_noise.transpose() * dt;
  M.bottomRightCorner<3, 3>() = A.transpose() * dt;
  const Eigen::Matrix<double, 6, 6> E = M.exp();
  SingerDiscretization out;
  out.Phi = E.bottomRightCorner<3, 3>().transpose();
  out.Q_unit = out.Phi * E.topRightCorner<3, 3>();
  out.Q_unit = 0.5 * (out.Q_unit + out.Q_unit.transpose());

  // U = int_0^dt exp(A s) ds B_mean, from exp([[A, B_mean], [0, 0]] dt).
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  N.topLeftCorner<3, 3>() = A * dt;
  N.topRightCorner<3, 1>() = B_mean * dt;
  out.U = N.exp().topRightCorner<3, 1>();
  return out;
}

double cs_accel_variance(double abar, const CsModelParams& params) {
  // Zhou & Kumar 1984: sigma_a^2 = (4 - pi) / pi * (a_max - abar)^2 for abar > 0, and
  // (4 - pi) / pi * (a_-max + abar)^2 for abar < 0; with symmetric limits a_-max = -a_max both read
  // (a_max - |abar|)^2. |abar| is clamped to a_max and sigma_a floored so the model never freezes.
  const double margin = std::max(0.0, params.max_accel_m_s2 - std::abs(abar));
  const double sigma2 = (4.0 - kPi) / kPi * margin * margin;
  return std::max(sigma2, params.min_accel_sigma_m_s2 * params.min_accel_sigma_m_s2);
}

ModelPrediction predict_cs(const StateVec& x, const StateMat& P, double dt, const CsModelParams& params) {
  SKYTRACK_CHECK(dt >= 0.0, "predict_cs needs dt >= 0");
  const SingerDiscretization s = singer_discretization(params.maneuver_frequency_1_s, dt);
  const StateMat Phi = embed(s.Phi, s.Phi);
  ModelPrediction out;
  out.x = Phi * x;
  for (int axis = 0; axis < 2; ++axis) {
    const double abar = x[state_index(2, axis)];
    for (int r = 0; r < 3; ++r) out.x[state_index(r, axis)] += s.U[r] * abar;
  }
  const Eigen::Matrix3d Qn = s.Q_unit * cs_accel_variance(x[state_index(2, 0)], params);
  const Eigen::Matrix3d Qe = s.Q_unit * cs_accel_variance(x[state_index(2, 1)], params);
  out.P = Phi * P * Phi.transpose() + embed(Qn, Qe);
  out.P = 0.5 * (out.P + out.P.transpose());
  return out;
}

}  // namespace skytrack::estimation
