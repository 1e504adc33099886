#include "skytrack/estimation/imm_ekf.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>

#include "skytrack/core/check.hpp"
#include "skytrack/core/geometry.hpp"

namespace skytrack::estimation {

const char* to_string(MotionModel m) {
  switch (m) {
    case MotionModel::kConstantVelocity: return "constant_velocity";
    case MotionModel::kCurrentStatistical: return "current_statistical";
  }
  return "unknown";
}

namespace {

constexpr int kCv = static_cast<int>(MotionModel::kConstantVelocity);
constexpr int kCs = static_cast<int>(MotionModel::kCurrentStatistical);

template <class M>
bool symmetric_positive_definite(const M& A) {
  if (!A.allFinite()) return false;
  if ((A - A.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, A.cwiseAbs().maxCoeff())) return false;
  return Eigen::LLT<Eigen::MatrixXd>(A).info() == Eigen::Success;
}

struct Predicted {
  std::array<ModelPrediction, kNumModels> models{};
  std::array<double, kNumModels> c_bar{};  // predicted model probabilities
};

}  // namespace

struct ImmEkf::Linearized {
  Vec2 innovation{0, 0};
  Eigen::Matrix<double, 2, kStateDim> H = Eigen::Matrix<double, 2, kStateDim>::Zero();
  Mat2 R = Mat2::Identity();
};

PositionMeasurement make_position_measurement(Timestamp t, const Vec3& p_world_vehicle_m, const RelativeTarget& rel,
                                              const Mat2& geolocation_covariance_m2,
                                              const Mat2& vehicle_position_covariance_m2) {
  PositionMeasurement z;
  z.t = t;
  z.p_world_m = (p_world_vehicle_m + rel.p_world_rel_m).head<2>();
  z.covariance_m2 = geolocation_covariance_m2 + vehicle_position_covariance_m2;
  return z;
}

Result<ImmEkf> ImmEkf::create(const ImmParams& p) {
  if (!(p.cv_mean_sojourn_s > 0.0) || !(p.cs_mean_sojourn_s > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "ImmEkf: cv_mean_sojourn_s and cs_mean_sojourn_s must be positive");
  if (!(p.initial_cs_probability >= p.min_model_probability && p.initial_cs_probability <= 1.0 - p.min_model_probability))
    return make_error(ErrorCode::kInvalidArgument,
                      "ImmEkf: initial_cs_probability must lie in [min_model_probability, 1 - min_model_probability]");
  if (!(p.cs.maneuver_frequency_1_s > 0.0) || !(p.cs.max_accel_m_s2 > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "ImmEkf: cs.maneuver_frequency_1_s and cs.max_accel_m_s2 must be positive");
  if (!(p.cv.accel_sigma_m_s2 >= 0.0) || !(p.cs.min_accel_sigma_m_s2 >= 0.0))
    return make_error(ErrorCode::kInvalidArgument, "ImmEkf: noise sigmas must be non-negative");
  return ImmEkf(p);
}

Status ImmEkf::initialize(const PositionMeasurement& z) {
  if (!z.p_world_m.allFinite()) return make_error(ErrorCode::kInvalidArgument, "ImmEkf::initialize: position is not finite");
  if (!symmetric_positive_definite(z.covariance_m2))
    return make_error(ErrorCode::kInvalidArgument,
                      "ImmEkf::initialize: measurement covariance must be symmetric positive definite");
  StateVec x = StateVec::Zero();
  x.segment<2>(state_index(0, 0)) = z.p_world_m;
  StateMat P = StateMat::Zero();
  P.block<2, 2>(state_index(0, 0), state_index(0, 0)) = z.covariance_m2;
  const double sv = params_.initial_velocity_sigma_m_s, sa = params_.initial_accel_sigma_m_s2;
  for (int axis = 0; axis < 2; ++axis) {
    P(state_index(1, axis), state_index(1, axis)) = sv * sv;
    P(state_index(2, axis), state_index(2, axis)) = sa * sa;
  }
  return initialize(z.t, x, P);
}

Status ImmEkf::initialize(Timestamp t, const StateVec& x, const StateMat& P) {
  if (!x.allFinite()) return make_error(ErrorCode::kInvalidArgument, "ImmEkf::initialize: state is not finite");
  if (!symmetric_positive_definite(P))
    return make_error(ErrorCode::kInvalidArgument, "ImmEkf::initialize: covariance must be symmetric positive definite");
  t_ = t;
  for (auto& m : models_) m = ModelPrediction{x, P};
  // The CV model carries no acceleration (eq. 3).
  for (int axis = 0; axis < 2; ++axis) {
    const int i = state_index(2, axis);
    models_[kCv].x[i] = 0.0;
    models_[kCv].P.row(i).setZero();
    models_[kCv].P.col(i).setZero();
  }
  mu_[kCs] = params_.initial_cs_probability;
  mu_[kCv] = 1.0 - mu_[kCs];
  nis_.fill(0.0);
  initialized_ = true;
  return ok_status();
}

Status ImmEkf::check_time(Timestamp t, const char* what) const {
  if (!initialized_)
    return make_error(ErrorCode::kFailedPrecondition, std::string("ImmEkf::") + what + ": called before initialize()");
  if (t < t_)
    return make_error(ErrorCode::kInvalidArgument, std::string("ImmEkf::") + what + ": time " +
                                                       std::to_string(t.seconds()) + " s is before the last step at " +
                                                       std::to_string(t_.seconds()) + " s (out of order)");
  if (to_seconds(t - t_) > params_.max_gap_s)
    return make_error(ErrorCode::kFailedPrecondition,
                      std::string("ImmEkf::") + what + ": gap of " + std::to_string(to_seconds(t - t_)) +
                          " s exceeds max_gap_s = " + std::to_string(params_.max_gap_s) + "; re-initialise");
  return ok_status();
}

namespace {

Predicted mix_and_predict_models(const std::array<ModelPrediction, kNumModels>& models,
                                 const std::array<double, kNumModels>& mu, double dt, const ImmParams& p) {
  // Markov switching over dt: stay with probability exp(-dt / tau), else switch to the other model.
  const double stay_cv = std::exp(-dt / p.cv_mean_sojourn_s);
  const double stay_cs = std::exp(-dt / p.cs_mean_sojourn_s);
  double pi[kNumModels][kNumModels];  // pi[i][j] = P(model j now | model i before)
  pi[kCv][kCv] = stay_cv;
  pi[kCv][kCs] = 1.0 - stay_cv;
  pi[kCs][kCs] = stay_cs;
  pi[kCs][kCv] = 1.0 - stay_cs;

  Predicted out;
  for (int j = 0; j < kNumModels; ++j) {
    double c = 0.0;
    for (int i = 0; i < kNumModels; ++i) c += pi[i][j] * mu[i];
    out.c_bar[j] = c;
    // Mixing: x0_j = sum_i mu_{i|j} x_i, P0_j = sum_i mu_{i|j} (P_i + dx dx^T),
    // mu_{i|j} = pi_ij mu_i / c_j. A model nothing flows into (c_j = 0) keeps its own state.
    StateVec x0 = models[j].x;
    StateMat P0 = models[j].P;
    if (c > 0.0) {
      x0.setZero();
      for (int i = 0; i < kNumModels; ++i) x0 += (pi[i][j] * mu[i] / c) * models[i].x;
      P0.setZero();
      for (int i = 0; i < kNumModels; ++i) {
        const StateVec dx = models[i].x - x0;
        P0 += (pi[i][j] * mu[i] / c) * (models[i].P + dx * dx.transpose());
      }
    }
    out.models[j] = j == kCv ? predict_cv(x0, P0, dt, p.cv) : predict_cs(x0, P0, dt, p.cs);
  }
  return out;
}

TargetEstimate combine(Timestamp t, const std::array<ModelPrediction, kNumModels>& models,
                       const std::array<double, kNumModels>& mu, const std::array<double, kNumModels>& nis) {
  TargetEstimate e;
  e.t = t;
  e.x.setZero();
  for (int j = 0; j < kNumModels; ++j) e.x += mu[j] * models[j].x;
  e.P.setZero();
  for (int j = 0; j < kNumModels; ++j) {
    const StateVec dx = models[j].x - e.x;
    e.P += mu[j] * (models[j].P + dx * dx.transpose());
  }
  e.P = 0.5 * (e.P + e.P.transpose());
  for (int j = 0; j < kNumModels; ++j) e.model_probability[j] = mu[j];
  e.nis = nis;
  return e;
}

void floor_probabilities(std::array<double, kNumModels>& mu, double floor) {
  double sum = 0.0;
  for (double& m : mu) {
    m = std::max(m, floor);
    sum += m;
  }
  for (double& m : mu) m /= sum;
}

}  // namespace

Status ImmEkf::predict(Timestamp t) {
  if (auto s = check_time(t, "predict"); !s) return s;
  const Predicted pr = mix_and_predict_models(models_, mu_, to_seconds(t - t_), params_);
  models_ = pr.models;
  mu_ = pr.c_bar;
  floor_probabilities(mu_, params_.min_model_probability);
  t_ = t;
  return ok_status();
}

template <class MeasurementFn>
Status ImmEkf::cycle(Timestamp t, MeasurementFn&& measure) {
  if (auto s = check_time(t, "update"); !s) return s;
  Predicted pr = mix_and_predict_models(models_, mu_, to_seconds(t - t_), params_);

  std::array<double, kNumModels> log_lik{};
  std::array<double, kNumModels> nis{};
  for (int j = 0; j < kNumModels; ++j) {
    ModelPrediction& m = pr.models[j];
    Result<Linearized> lin = measure(m.x);
    if (!lin) return lin.error();
    const auto& H = lin->H;
    const Mat2 S = H * m.P * H.transpose() + lin->R;
    const Eigen::LLT<Mat2> llt(S);
    if (llt.info() != Eigen::Success)
      return make_error(ErrorCode::kInternal, "ImmEkf::update: innovation covariance is not positive definite");
    const Eigen::Matrix<double, kStateDim, 2> K = llt.solve(H * m.P).transpose();
    const Vec2& y = lin->innovation;
    m.x += K * y;
    // Joseph form keeps P symmetric positive semi-definite.
    const StateMat I_KH = StateMat::Identity() - K * H;
    m.P = I_KH * m.P * I_KH.transpose() + K * lin->R * K.transpose();
    m.P = 0.5 * (m.P + m.P.transpose());
    nis[j] = y.dot(llt.solve(y));
    const double log_det_S = 2.0 * std::log(llt.matrixL()(0, 0) * llt.matrixL()(1, 1));
    log_lik[j] = -0.5 * (nis[j] + log_det_S + 2.0 * std::log(2.0 * kPi));
  }
  // Model probability update, in logs so that a far-off measurement does not underflow both.
  const double max_log = *std::max_element(log_lik.begin(), log_lik.end());
  std::array<double, kNumModels> mu{};
  double sum = 0.0;
  for (int j = 0; j < kNumModels; ++j) {
    mu[j] = pr.c_bar[j] * std::exp(log_lik[j] - max_log);
    sum += mu[j];
  }
  if (!(sum > 0.0) || !std::isfinite(sum))
    return make_error(ErrorCode::kInternal, "ImmEkf::update: model likelihoods are not finite");
  for (double& m : mu) m /= sum;
  floor_probabilities(mu, params_.min_model_probability);

  models_ = pr.models;
  mu_ = mu;
  nis_ = nis;
  t_ = t;
  return ok_status();
}

Status ImmEkf::update(const PositionMeasurement& z) {
  if (!z.p_world_m.allFinite()) return make_error(ErrorCode::kInvalidArgument, "ImmEkf::update: position is not finite");
  if (!symmetric_positive_definite(z.covariance_m2))
    return make_error(ErrorCode::kInvalidArgument,
                      "ImmEkf::update: position covariance must be symmetric positive definite");
  return cycle(z.t, [&](const StateVec& x) -> Result<Linearized> {
    Linearized l;
    l.H(0, state_index(0, 0)) = 1.0;
    l.H(1, state_index(0, 1)) = 1.0;
    l.innovation = z.p_world_m - x.segment<2>(state_index(0, 0));
    l.R = z.covariance_m2;
    return l;
  });
}

Status ImmEkf::update(const RangeBearingMeasurement& z) {
  if (!z.p_world_observer_m.allFinite() || !std::isfinite(z.range_m) || !std::isfinite(z.azimuth_rad) || z.range_m < 0.0)
    return make_error(ErrorCode::kInvalidArgument,
                      "ImmEkf::update: range-bearing measurement must be finite with range_m >= 0");
  if (!symmetric_positive_definite(z.covariance))
    return make_error(ErrorCode::kInvalidArgument,
                      "ImmEkf::update: range-bearing covariance must be symmetric positive definite");
  return cycle(z.t, [&](const StateVec& x) -> Result<Linearized> {
    const Vec2 rel = x.segment<2>(state_index(0, 0)) - z.p_world_observer_m;
    const double r = rel.norm();
    if (r < 1e-3)
      return make_error(ErrorCode::kInvalidArgument,
                        "ImmEkf::update: predicted target is at the observer; azimuth is undefined (use a position "
                        "measurement)");
    Linearized l;
    // h(x) = (|rel|, atan2(rel_e, rel_n)); H = dh/dx at the predicted state (the EKF linearisation).
    l.H(0, state_index(0, 0)) = rel.x() / r;
    l.H(0, state_index(0, 1)) = rel.y() / r;
    l.H(1, state_index(0, 0)) = -rel.y() / (r * r);
    l.H(1, state_index(0, 1)) = rel.x() / (r * r);
    l.innovation = Vec2(z.range_m - r, wrap_angle(z.azimuth_rad - std::atan2(rel.y(), rel.x())));
    l.R = z.covariance;
    return l;
  });
}

TargetEstimate ImmEkf::estimate() const {
  SKYTRACK_CHECK(initialized_, "ImmEkf::estimate() before initialize()");
  return combine(t_, models_, mu_, nis_);
}

Result<TargetEstimate> ImmEkf::predicted(Timestamp t) const {
  ImmEkf copy = *this;
  if (auto s = copy.predict(t); !s) return s.error();
  return copy.estimate();
}

}  // namespace skytrack::estimation
