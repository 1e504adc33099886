#include "skytrack/sim/lti.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include "skytrack/core/check.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace skytrack::sim {

namespace {

std::vector<double> poly_mul(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) return {};
  std::vector<double> out(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) out[i + j] += a[i] * b[j];
  return out;
}

// Removes leading zero coefficients (keeps at least one).
std::vector<double> trim(std::vector<double> p) {
  std::size_t k = 0;
  while (k + 1 < p.size() && p[k] == 0.0) ++k;
  p.erase(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(k));
  return p;
}

}  // namespace

TransferFunction TransferFunction::operator*(const TransferFunction& other) const {
  return {poly_mul(num, other.num), poly_mul(den, other.den)};
}

double TransferFunction::dc_gain() const {
  const double n0 = num.empty() ? 0.0 : num.back();
  const double d0 = den.empty() ? 0.0 : den.back();
  if (d0 == 0.0) return n0 == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), n0);
  return n0 / d0;
}

TransferFunction TransferFunction::derivative() const {
  std::vector<double> n = num;
  n.push_back(0.0);
  return {n, den};
}

Result<StateSpace> to_state_space(const TransferFunction& tf_in) {
  if (tf_in.num.empty() || tf_in.den.empty())
    return make_error(ErrorCode::kInvalidArgument, "transfer function: empty numerator or denominator");
  const std::vector<double> num = trim(tf_in.num);
  std::vector<double> den = trim(tf_in.den);
  if (den.front() == 0.0) return make_error(ErrorCode::kInvalidArgument, "transfer function: zero denominator");
  const int n = static_cast<int>(den.size()) - 1;
  if (static_cast<int>(num.size()) - 1 > n)
    return make_error(ErrorCode::kInvalidArgument,
                      "transfer function: improper (numerator degree " + std::to_string(num.size() - 1) +
                          " > denominator degree " + std::to_string(n) + ")");
  // Normalise to a monic denominator s^n + a1 s^(n-1) + ... + an.
  const double lead = den.front();
  for (double& c : den) c /= lead;
  std::vector<double> b(static_cast<std::size_t>(n) + 1, 0.0);  // numerator padded to degree n
  for (std::size_t i = 0; i < num.size(); ++i) b[b.size() - num.size() + i] = num[i] / lead;

  StateSpace ss;
  ss.D = b[0];
  ss.A = Eigen::MatrixXd::Zero(n, n);
  ss.B = Eigen::VectorXd::Zero(n);
  ss.C = Eigen::RowVectorXd::Zero(n);
  if (n == 0) return ss;
  // Controllable canonical form: x1' = x2, ..., xn' = -an x1 - ... - a1 xn + u;
  // y = sum_i (b_{n-i+1} - a_{n-i+1} b0) x_i + b0 u.
  for (int i = 0; i + 1 < n; ++i) ss.A(i, i + 1) = 1.0;
  for (int i = 0; i < n; ++i) ss.A(n - 1, i) = -den[static_cast<std::size_t>(n - i)];
  ss.B(n - 1) = 1.0;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(n - i);
    ss.C(i) = b[k] - den[k] * b[0];
  }
  return ss;
}

ZohStep zoh(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, double T_s) {
  const auto n = A.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = A * T_s;
  M.topRightCorner(n, 1) = B * T_s;
  const Eigen::MatrixXd E = M.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, 1)};
}

DiscreteStateSpace discretize_zoh(const StateSpace& ss, double Ts_s, int delay_samples) {
  const ZohStep z = zoh(ss.A, ss.B, Ts_s);
  return {z.Ad, z.Bd, ss.C, ss.D, Ts_s, delay_samples};
}

MultiOutputStateSpace series_outputs(const StateSpace& g1, const StateSpace& g2) {
  const auto n1 = g1.A.rows(), n2 = g2.A.rows();
  MultiOutputStateSpace m;
  m.A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  m.A.topLeftCorner(n1, n1) = g1.A;
  m.A.bottomLeftCorner(n2, n1) = g2.B * g1.C;
  m.A.bottomRightCorner(n2, n2) = g2.A;
  m.B = Eigen::VectorXd::Zero(n1 + n2);
  m.B.head(n1) = g1.B;
  m.B.tail(n2) = g2.B * g1.D;
  m.C = Eigen::MatrixXd::Zero(2, n1 + n2);
  m.C.row(0).head(n1) = g1.C;
  m.C.row(1).head(n1) = g2.D * g1.C;
  m.C.row(1).tail(n2) = g2.C;
  m.D = Eigen::Vector2d(g1.D, g2.D * g1.D);
  return m;
}

MultiOutputStateSpace with_derivative_output(const StateSpace& g) {
  SKYTRACK_CHECK(g.D == 0.0, "with_derivative_output needs a strictly proper system");
  MultiOutputStateSpace m;
  m.A = g.A;
  m.B = g.B;
  m.C = Eigen::MatrixXd(2, g.A.rows());
  m.C.row(0) = g.C;
  m.C.row(1) = g.C * g.A;
  m.D = Eigen::Vector2d(g.D, g.C.dot(g.B));
  return m;
}

LtiBlock::LtiBlock(MultiOutputStateSpace ss) : ss_(std::move(ss)), x_(Eigen::VectorXd::Zero(ss_.A.rows())) {}

void LtiBlock::advance(int64_t dt_ns) {
  if (dt_ns <= 0 || x_.size() == 0) return;
  auto it = cache_.find(dt_ns);
  if (it == cache_.end()) {
    if (cache_.size() > 64) cache_.clear();  // bounded: irregular steps must not grow it without end
    it = cache_.emplace(dt_ns, zoh(ss_.A, ss_.B, static_cast<double>(dt_ns) * 1e-9)).first;
  }
  x_ = it->second.Ad * x_ + it->second.Bd * u_;
}

}  // namespace skytrack::sim
