#pragma once
// Analytic step responses of transfer functions given as a numerator and a list of denominator factors
// (first or second order), by partial fractions over the poles found with the quadratic formula.
// Independent of the state-space code under test.

#include <complex>
#include <vector>

namespace skytrack::sim::test {

struct FactoredTf {
  std::vector<double> num;                  // descending powers of s
  std::vector<std::vector<double>> factors; // each {a, b} (a s + b) or {a, b, c} (a s^2 + b s + c)
};

inline std::complex<double> poly_at(const std::vector<double>& p, std::complex<double> s) {
  std::complex<double> y = 0.0;
  for (double c : p) y = y * s + c;
  return y;
}

// Unit-step response y(t) for distinct, non-zero poles: y = N(0)/D(0) + sum_i N(p_i) / (p_i D'(p_i)) e^{p_i t}.
inline double step_response(const FactoredTf& tf, double t) {
  if (t < 0.0) return 0.0;
  std::vector<std::complex<double>> poles;
  double lead = 1.0, d0 = 1.0;
  for (const auto& f : tf.factors) {
    lead *= f[0];
    d0 *= f.back();
    if (f.size() == 2) {
      poles.emplace_back(-f[1] / f[0], 0.0);
    } else {
      const std::complex<double> disc = std::sqrt(std::complex<double>(f[1] * f[1] - 4.0 * f[0] * f[2], 0.0));
      poles.push_back((-f[1] + disc) / (2.0 * f[0]));
      poles.push_back((-f[1] - disc) / (2.0 * f[0]));
    }
  }
  std::complex<double> y = poly_at(tf.num, 0.0) / d0;
  for (std::size_t i = 0; i < poles.size(); ++i) {
    std::complex<double> dprime = lead;
    for (std::size_t j = 0; j < poles.size(); ++j)
      if (j != i) dprime *= poles[i] - poles[j];
    y += poly_at(tf.num, poles[i]) / (poles[i] * dprime) * std::exp(poles[i] * t);
  }
  return y.real();
}

}  // namespace skytrack::sim::test
