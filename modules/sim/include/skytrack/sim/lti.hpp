#pragma once
// Linear time-invariant systems for the identified vehicle models: transfer functions, their state-space
// realisation, and exact zero-order-hold (ZOH) discretisation.
//
// ZOH is the discretisation seed 003 uses (section 3.3: "the transfer functions are discretized using the
// zero order hold method, which assumes the control inputs are piece wise constant over the sample time");
// it is exact for inputs that are constant between samples, which is how a sampled command reaches the
// vehicle. It is computed with Van Loan's augmented matrix exponential:
//   exp([[A, B], [0, 0]] * T) = [[Ad, Bd], [0, I]],  Ad = e^{AT},  Bd = integral_0^T e^{As} ds B.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::sim {

// Polynomial ratio in s, coefficients in descending powers: num = {b0, b1, ...} means b0 s^m + b1 s^(m-1) ...
struct TransferFunction {
  std::vector<double> num;
  std::vector<double> den;

  // Product G1(s) G2(s) (series connection).
  [[nodiscard]] TransferFunction operator*(const TransferFunction& other) const;
  // G(0); infinite for a pure integrator (den(0) = 0).
  [[nodiscard]] double dc_gain() const;
  // Multiplies by s (the derivative of the output), e.g. velocity from an altitude transfer function.
  [[nodiscard]] TransferFunction derivative() const;
};

// Continuous state space dx/dt = A x + B u, y = C x + D u (single input, single output).
struct StateSpace {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double D = 0.0;
};

// Controllable canonical realisation. Errors for an improper (deg num > deg den) or empty transfer
// function, or a zero leading denominator coefficient.
Result<StateSpace> to_state_space(const TransferFunction& tf);

// ZOH transition over a duration T: x(t+T) = Ad x(t) + Bd u for u held constant.
struct ZohStep {
  Eigen::MatrixXd Ad;
  Eigen::VectorXd Bd;
};
ZohStep zoh(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, double T_s);

// Discrete state space x_{k+1} = Ad x_k + Bd u_{k-d}, y_k = C x_k + D u_{k-d}: the ZOH discretisation at
// sample time Ts with an input delay of d whole samples (seed 003: Ts = 0.065 s, d = 4).
struct DiscreteStateSpace {
  Eigen::MatrixXd Ad;
  Eigen::VectorXd Bd;
  Eigen::RowVectorXd C;
  double D = 0.0;
  double Ts_s = 0.0;
  int delay_samples = 0;
};
DiscreteStateSpace discretize_zoh(const StateSpace& ss, double Ts_s, int delay_samples = 0);

// Single input, several outputs: y = C x + D u (one row of C and entry of D per output).
struct MultiOutputStateSpace {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::MatrixXd C;
  Eigen::VectorXd D;
};
// Outputs {y1, y2} of the series connection u -> G1 -> y1 -> G2 -> y2.
MultiOutputStateSpace series_outputs(const StateSpace& g1, const StateSpace& g2);
// Outputs {y, dy/dt} of a strictly proper system (D = 0): dy/dt = C A x + C B u.
MultiOutputStateSpace with_derivative_output(const StateSpace& g);

// An LTI block propagated exactly over any duration with its input held (ZOH between calls).
// Transition matrices are cached per duration in nanoseconds (a simulation uses a handful of them).
class LtiBlock {
 public:
  LtiBlock() = default;
  explicit LtiBlock(MultiOutputStateSpace ss);

  void reset() { x_.setZero(x_.size()); }
  void set_input(double u) { u_ = u; }
  [[nodiscard]] double input() const { return u_; }
  void advance(int64_t dt_ns);
  [[nodiscard]] double output(int i) const { return ss_.C.row(i).dot(x_) + ss_.D(i) * u_; }
  [[nodiscard]] const Eigen::VectorXd& state() const { return x_; }
  [[nodiscard]] const MultiOutputStateSpace& model() const { return ss_; }

 private:
  MultiOutputStateSpace ss_;
  Eigen::VectorXd x_;
  double u_ = 0.0;
  std::map<int64_t, ZohStep> cache_;
};

}  // namespace skytrack::sim
