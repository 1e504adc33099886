#pragma once
// Target motion models of the IMM-EKF (seed 000 section IV-B, eq. 3-4), on one shared state so the
// IMM can mix them: x = [p_n, p_e, v_n, v_e, a_n, a_e] (world NED horizontal plane; m, m/s, m/s^2).
//
// Constant velocity, eq. 3: X(k+1) = [1 t; 0 1] X(k) + [t^2/2; t] w(k) per axis, w a discrete white
// acceleration (the "discretised white noise acceleration" model). On the shared state its
// acceleration component is held at zero with zero variance.
//
// Current statistical model, eq. 4: X(k+1) = Phi(k) X(k) + U(k) abar(k) + w(k), the Singer model with
// an adaptive mean (Zhou Hongren and Kumar, "A 'current' statistical model and adaptive algorithm for
// estimating maneuvering targets", AIAA JGCD 1984; seed 000's ref. [22]). Per axis, in continuous time
//   da/dt = -alpha a + alpha abar + w_c,   E[w_c w_c] = 2 alpha sigma_a^2,
// with the adaptive variance sigma_a^2 = (4 - pi) / pi * (a_max - |abar|)^2. The paper prints no
// Phi, U or Q; here they are the exact discretisation of that equation (Van Loan's method), which
// reproduces the closed forms in Zhou's paper. abar(k) is the model's own current (mixed) acceleration
// estimate, as in Zhou's "current" mean.

#include <Eigen/Core>

namespace skytrack::estimation {

constexpr int kStateDim = 6;
using StateVec = Eigen::Matrix<double, kStateDim, 1>;
using StateMat = Eigen::Matrix<double, kStateDim, kStateDim>;

// Index of axis `axis` (0 north, 1 east) of derivative `order` (0 position, 1 velocity, 2 acceleration).
constexpr int state_index(int order, int axis) { return 2 * order + axis; }

struct CvModelParams {
  double accel_sigma_m_s2 = 0.3;  // std of w(k) in eq. 3, per axis; m/s^2 (assumed: a walking person's drift)
  template <class V>
  void visit(V& v) {
    v.field("accel_sigma_m_s2", accel_sigma_m_s2, 0.0, 100.0);
  }
};

struct CsModelParams {
  double maneuver_frequency_1_s = 0.5;  // alpha = 1 / manoeuvre time constant; 1/s (assumed: person turns in ~2 s)
  double max_accel_m_s2 = 3.0;          // a_max of the adaptive variance; m/s^2 (assumed: brisk walk/jog)
  double min_accel_sigma_m_s2 = 0.2;    // floor of sigma_a as |abar| nears a_max; m/s^2 (assumed)
  template <class V>
  void visit(V& v) {
    v.field("maneuver_frequency_1_s", maneuver_frequency_1_s, 1e-3, 100.0);
    v.field("max_accel_m_s2", max_accel_m_s2, 1e-3, 100.0);
    v.field("min_accel_sigma_m_s2", min_accel_sigma_m_s2, 0.0, 100.0);
  }
};

struct ModelPrediction {
  StateVec x = StateVec::Zero();
  StateMat P = StateMat::Zero();
};

// Eq. 3 over dt seconds.
ModelPrediction predict_cv(const StateVec& x, const StateMat& P, double dt_s, const CvModelParams& params);
// Eq. 4 over dt seconds, with abar = the acceleration in x.
ModelPrediction predict_cs(const StateVec& x, const StateMat& P, double dt_s, const CsModelParams& params);

// One axis of the Singer/current-statistical discretisation: state [p, v, a].
struct SingerDiscretization {
  Eigen::Matrix3d Phi = Eigen::Matrix3d::Identity();  // state matrix of eq. 4
  Eigen::Vector3d U = Eigen::Vector3d::Zero();        // control matrix of eq. 4 (input abar)
  Eigen::Matrix3d Q_unit = Eigen::Matrix3d::Zero();   // process noise covariance for sigma_a = 1
};
SingerDiscretization singer_discretization(double alpha_1_s, double dt_s);

// sigma_a^2 of the current statistical model for a current mean acceleration abar (one axis).
double cs_accel_variance(double abar_m_s2, const CsModelParams& params);

}  // namespace skytrack::estimation
