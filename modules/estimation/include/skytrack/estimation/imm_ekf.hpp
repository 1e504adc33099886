#pragma once
// Interacting Multiple Model extended Kalman filter of seed 000 section IV-B: the constant-velocity
// model (eq. 3) and the current-statistical model (eq. 4) fused by the IMM algorithm of Blom and
// Bar-Shalom (seed 000's ref. [21]; Bar-Shalom et al. 2001, section 11.6.6): mixing, model-matched
// prediction and update, model probability update, combination.
//
// The target state lives in the world (NED) horizontal plane, x = [p_n, p_e, v_n, v_e, a_n, a_e]
// (motion_models.hpp). Measurements are either the located target position (geolocation.hpp plus
// the vehicle position: linear) or range and azimuth from the vehicle (nonlinear: the EKF part).
// Every step is time-stamped; the model transition probabilities follow from mean sojourn times so
// they stay right when frames are dropped (p_ii = exp(-dt / tau_i)).

#include <array>
#include <string>

#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/estimation/geolocation.hpp"
#include "skytrack/estimation/motion_models.hpp"

namespace skytrack::estimation {

enum class MotionModel { kConstantVelocity = 0, kCurrentStatistical = 1 };
constexpr int kNumModels = 2;
const char* to_string(MotionModel m);

struct ImmParams {
  CvModelParams cv;                       // eq. 3
  CsModelParams cs;                       // eq. 4
  double cv_mean_sojourn_s = 5.0;         // mean time the target keeps a constant velocity; s (assumed: pedestrian)
  double cs_mean_sojourn_s = 2.0;         // mean duration of a manoeuvre; s (assumed: pedestrian)
  double initial_cs_probability = 0.2;    // prior probability of the manoeuvre model (assumed)
  double initial_velocity_sigma_m_s = 2.0;   // prior std of each velocity axis at initialisation; m/s (walking <= 2 m/s)
  double initial_accel_sigma_m_s2 = 1.0;     // prior std of each acceleration axis; m/s^2 (assumed)
  double min_model_probability = 1e-4;    // floor on each model probability so none is locked out
  double max_gap_s = 10.0;                // longest predict/update gap accepted; beyond it re-initialise; s
  template <class V>
  void visit(V& v) {
    v.section("cv", cv);
    v.section("cs", cs);
    v.field("cv_mean_sojourn_s", cv_mean_sojourn_s, 1e-3, 1e6);
    v.field("cs_mean_sojourn_s", cs_mean_sojourn_s, 1e-3, 1e6);
    v.field("initial_cs_probability", initial_cs_probability, 0.0, 1.0);
    v.field("initial_velocity_sigma_m_s", initial_velocity_sigma_m_s, 1e-6, 1e3);
    v.field("initial_accel_sigma_m_s2", initial_accel_sigma_m_s2, 1e-6, 1e3);
    v.field("min_model_probability", min_model_probability, 0.0, 0.1);
    v.field("max_gap_s", max_gap_s, 1e-3, 1e6);
  }
};

// The target's horizontal position in the world, e.g. p_world_vehicle + RelativeTarget::p_world_rel_m.
struct PositionMeasurement {
  Timestamp t;
  Vec2 p_world_m{0, 0};                     // (north, east)
  Mat2 covariance_m2 = Mat2::Identity();    // e.g. horizontal_covariance() plus vehicle position noise
};

// The located target as a filter measurement: p_world = p_world_vehicle + rel.p_world_rel_m, with
// the geolocation covariance (horizontal_covariance) plus the vehicle's horizontal position covariance.
PositionMeasurement make_position_measurement(Timestamp t, const Vec3& p_world_vehicle_m, const RelativeTarget& rel,
                                              const Mat2& geolocation_covariance_m2,
                                              const Mat2& vehicle_position_covariance_m2 = Mat2::Zero());

// Horizontal range and azimuth of the target from an observer at a known position.
struct RangeBearingMeasurement {
  Timestamp t;
  Vec2 p_world_observer_m{0, 0};            // (north, east) of the vehicle
  double range_m = 0.0;                     // horizontal distance d of eq. 2
  double azimuth_rad = 0.0;                 // atan2(east, north) of the target from the observer
  Mat2 covariance = Mat2::Identity();       // of (range_m, azimuth_rad); m^2, m rad, rad^2
};

struct TargetEstimate {
  Timestamp t;
  StateVec x = StateVec::Zero();            // combined IMM state
  StateMat P = StateMat::Identity();        // combined IMM covariance
  std::array<double, kNumModels> model_probability{};  // indexed by MotionModel
  std::array<double, kNumModels> nis{};     // normalised innovation squared of each model's last update
  [[nodiscard]] Vec2 p_world_m() const { return x.segment<2>(state_index(0, 0)); }
  [[nodiscard]] Vec2 v_world_m_s() const { return x.segment<2>(state_index(1, 0)); }
  [[nodiscard]] Vec2 a_world_m_s2() const { return x.segment<2>(state_index(2, 0)); }
  [[nodiscard]] double probability(MotionModel m) const { return model_probability[static_cast<int>(m)]; }
};

class ImmEkf {
 public:
  // Validates the parameters (sojourn times, probabilities) beyond their ranges.
  static Result<ImmEkf> create(const ImmParams& params);

  // Starts from a position measurement: zero velocity and acceleration with the prior sigmas.
  Status initialize(const PositionMeasurement& z);
  // Starts from a full state; P must be symmetric positive definite.
  Status initialize(Timestamp t, const StateVec& x, const StateMat& P);
  void reset() { initialized_ = false; }
  [[nodiscard]] bool initialized() const { return initialized_; }

  // Mixing and model-matched prediction to time t (no measurement; e.g. while the target is lost).
  Status predict(Timestamp t);
  // A full IMM cycle ending with the measurement at z.t (which must not be before the last step).
  Status update(const PositionMeasurement& z);
  Status update(const RangeBearingMeasurement& z);

  // The combined estimate at the last step; requires initialized().
  [[nodiscard]] TargetEstimate estimate() const;
  // The combined estimate extrapolated to t without changing the filter (e.g. for control latency).
  [[nodiscard]] Result<TargetEstimate> predicted(Timestamp t) const;
  // One model's state and covariance at the last step.
  [[nodiscard]] ModelPrediction model_state(MotionModel m) const { return models_[static_cast<int>(m)]; }
  [[nodiscard]] const ImmParams& params() const { return params_; }

 private:
  explicit ImmEkf(const ImmParams& params) : params_(params) {}
  Status check_time(Timestamp t, const char* what) const;
  struct Linearized;
  template <class MeasurementFn>
  Status cycle(Timestamp t, MeasurementFn&& measure);

  ImmParams params_;
  bool initialized_ = false;
  Timestamp t_;
  std::array<ModelPrediction, kNumModels> models_{};
  std::array<double, kNumModels> mu_{};
  std::array<double, kNumModels> nis_{};
};

}  // namespace skytrack::estimation
