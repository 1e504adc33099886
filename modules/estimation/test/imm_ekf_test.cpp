// IMM-EKF (seed 000 section IV-B) on seeded simulated measurements with known truth.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "skytrack/core/params.hpp"
#include "skytrack/core/random.hpp"
#include "skytrack/estimation/consistency.hpp"
#include "skytrack/estimation/geolocation.hpp"
#include "skytrack/estimation/imm_ekf.hpp"

namespace skytrack::estimation {
namespace {

constexpr double kDt = 0.1;  // seed 000: 10 Hz control/estimation rate

// Measurement noise of the located target for the seed-000 geometry: 5 m altitude, 45 deg off nadir.
Mat2 geolocation_R() {
  const PinholeCamera cam = PinholeCamera::from_hfov(640, 360, deg_to_rad(90.0));
  GeolocationInput in;
  in.uv_px = Vec2(cam.intrinsics().cx_px, cam.intrinsics().cy_px);
  in.gimbal = GimbalAngles{0.3, pitch_from_off_nadir(deg_to_rad(45.0))};
  in.R_world_base = rotation_from_ypr(0.6, 0.0, 0.0);
  in.altitude_m = 5.0;
  auto R = horizontal_covariance(cam, in, GeolocationNoise{});
  EXPECT_TRUE(R.ok());
  return *R;
}

Vec2 draw(Rng& rng, const Mat2& cov) {
  const Mat2 L = cov.llt().matrixL();
  return L * Vec2(rng.normal(), rng.normal());
}

// Truth that is a realisation of exactly the hybrid system the IMM assumes: the mode is a Markov
// chain with the filter's sojourn times; CV steps draw eq. 3's white acceleration, manoeuvre steps
// follow the current statistical model (eq. 4, mean acceleration = the current one). On entering CV
// the acceleration drops to zero, as the CV model has none.
struct ModelTruth {
  ImmParams p;
  Rng rng;
  StateVec x = StateVec::Zero();
  bool manoeuvre = false;
  void step() {
    const double tau = manoeuvre ? p.cs_mean_sojourn_s : p.cv_mean_sojourn_s;
    if (rng.bernoulli(1.0 - std::exp(-kDt / tau))) manoeuvre = !manoeuvre;
    if (!manoeuvre) {
      for (int axis = 0; axis < 2; ++axis) {
        const double w = rng.normal(0.0, p.cv.accel_sigma_m_s2);
        x[state_index(0, axis)] += x[state_index(1, axis)] * kDt + 0.5 * w * kDt * kDt;
        x[state_index(1, axis)] += w * kDt;
        x[state_index(2, axis)] = 0.0;
      }
      return;
    }
    const auto s = singer_discretization(p.cs.maneuver_frequency_1_s, kDt);
    const Eigen::Matrix3d L_unit = s.Q_unit.llt().matrixL();
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector3d xa(x[state_index(0, axis)], x[state_index(1, axis)], x[state_index(2, axis)]);
      const double sigma = std::sqrt(cs_accel_variance(xa[2], p.cs));
      xa = s.Phi * xa + s.U * xa[2] + sigma * (L_unit * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
      for (int r = 0; r < 3; ++r) x[state_index(r, axis)] = xa[r];
    }
  }
};

// Average NEES of position and velocity over Monte Carlo runs, at every time step, against the
// two-sided 95% chi-square interval (Bar-Shalom et al. 2001, 5.4.2).
TEST(ImmEkf, NeesIsWithinChiSquareBoundsOnModelTruth) {
  const ImmParams params;
  const Mat2 R = geolocation_R();
  const int runs = 50, steps = 400;
  std::vector<double> anees(steps, 0.0);
  double manoeuvre_fraction = 0.0;
  for (int run = 0; run < runs; ++run) {
    ModelTruth truth{params, Rng(static_cast<uint64_t>(run), "imm_truth")};
    Rng noise(static_cast<uint64_t>(run), "imm_noise");
    truth.manoeuvre = truth.rng.bernoulli(params.initial_cs_probability);
    truth.x[state_index(1, 0)] = truth.rng.normal(0.0, params.initial_velocity_sigma_m_s);
    truth.x[state_index(1, 1)] = truth.rng.normal(0.0, params.initial_velocity_sigma_m_s);
    auto f = ImmEkf::create(params);
    ASSERT_TRUE(f.ok());
    for (int k = 0; k < steps; ++k) {
      const double t = k * kDt;
      if (k > 0) truth.step();
      manoeuvre_fraction += truth.manoeuvre / static_cast<double>(runs * steps);
      PositionMeasurement z{Timestamp::from_seconds(t), truth.x.segment<2>(0) + draw(noise, R), R};
      const Status s = k == 0 ? f->initialize(z) : f->update(z);
      ASSERT_TRUE(s.ok()) << s.error().message;
      const TargetEstimate e = f->estimate();
      const Eigen::Vector4d err = (truth.x - e.x).head<4>();
      anees[k] += nees(err, e.P.topLeftCorner<4, 4>()) / runs;
    }
  }
  const Interval bounds = anees_interval(4, runs, 0.95);
  int inside = 0;
  double mean = 0.0;
  for (double a : anees) {
    inside += bounds.contains(a);
    mean += a / steps;
  }
  const double fraction_inside = static_cast<double>(inside) / steps;
  std::printf("IMM ANEES (pos+vel, %d runs, %.0f%% of time manoeuvring): mean %.3f, %.1f%% of steps inside the 95%% "
              "interval [%.3f, %.3f]\n",
              runs, 100 * manoeuvre_fraction, mean, 100 * fraction_inside, bounds.lo, bounds.hi);
  // The run- and time-averaged NEES must sit inside the interval. Per step, the IMM's Gaussian-mixture
  // approximation makes NEES heavier-tailed than chi-square, so fewer than 95% of the steps fall
  // inside; the excursions are on both sides (measured with these seeds: 74% inside, 50 steps below
  // and 55 above), i.e. the filter is neither optimistic nor pessimistic on average.
  EXPECT_TRUE(bounds.contains(mean)) << mean;
  EXPECT_GT(fraction_inside, 0.70);
}

// Deterministic manoeuvres of a walking target: a turn at 2 m/s^2 lateral acceleration and a
// sprint-and-stop, between straight walks.
struct Scenario {
  Vec2 p{0, 0}, v{1.2, 0.5};
  Vec2 a_now{0, 0};
  static bool turning(double t) { return t >= 15 && t < 19; }
  static bool surging(double t) { return t >= 35 && t < 38; }
  static bool manoeuvring(double t) { return turning(t) || surging(t); }
  void step(double t) {
    Vec2 a = Vec2::Zero();
    if (turning(t)) a = 2.0 * Vec2(-v.y(), v.x()).normalized();
    if (surging(t)) a = (t < 36.5 ? 2.0 : -2.0) * v.normalized();
    // exact-enough integration at 100 substeps
    for (int i = 0; i < 100; ++i) {
      if (turning(t)) a = 2.0 * Vec2(-v.y(), v.x()).normalized();
      p += v * (kDt / 100) + 0.5 * a * std::pow(kDt / 100, 2);
      v += a * (kDt / 100);
    }
    a_now = a;
  }
};

// A plain constant-velocity Kalman filter (eq. 3 alone), the single-model baseline.
struct CvKalman {
  StateVec x = StateVec::Zero();
  StateMat P = StateMat::Zero();
  CvModelParams p;
  void update(const Vec2& z, const Mat2& R) {
    const auto pr = predict_cv(x, P, kDt, p);
    x = pr.x;
    P = pr.P;
    Eigen::Matrix<double, 2, kStateDim> H = Eigen::Matrix<double, 2, kStateDim>::Zero();
    H(0, 0) = H(1, 1) = 1;
    const Mat2 S = H * P * H.transpose() + R;
    const Eigen::Matrix<double, kStateDim, 2> K = P * H.transpose() * S.inverse();
    x += K * (z - H * x);
    P = (StateMat::Identity() - K * H) * P;
  }
};

TEST(ImmEkf, ManoeuvreModelTakesOverDuringManoeuvres) {
  const ImmParams params;
  const Mat2 R = geolocation_R();
  const int runs = 20, steps = 500;
  double mu_manoeuvre = 0, n_manoeuvre = 0, mu_straight = 0, n_straight = 0;
  double se_imm = 0, se_cv = 0, n_se = 0;
  for (int run = 0; run < runs; ++run) {
    Scenario truth;
    Rng noise(static_cast<uint64_t>(run), "imm_manoeuvre_noise");
    auto f = ImmEkf::create(params);
    ASSERT_TRUE(f.ok());
    CvKalman cv;
    for (int k = 0; k < steps; ++k) {
      const double t = k * kDt;
      if (k > 0) truth.step(t);
      const Vec2 z_p = truth.p + draw(noise, R);
      PositionMeasurement z{Timestamp::from_seconds(t), z_p, R};
      if (k == 0) {
        ASSERT_TRUE(f->initialize(z).ok());
        cv.x.head<2>() = z_p;
        cv.P = f->estimate().P;
        cv.P.bottomRightCorner<2, 2>().setZero();
        continue;
      }
      ASSERT_TRUE(f->update(z).ok());
      cv.update(z_p, R);
      const TargetEstimate e = f->estimate();
      const double mu = e.probability(MotionModel::kCurrentStatistical);
      // Windows: a manoeuvre after its first 0.5 s; straight walking from 3 s after any manoeuvre.
      if (Scenario::manoeuvring(t) && Scenario::manoeuvring(t - 0.5)) {
        mu_manoeuvre += mu;
        ++n_manoeuvre;
        se_imm += (e.v_world_m_s() - truth.v).squaredNorm();
        se_cv += (cv.x.segment<2>(2) - truth.v).squaredNorm();
        ++n_se;
      } else if (t > 5 && !Scenario::manoeuvring(t) && !Scenario::manoeuvring(t - 3.0) &&
                 !Scenario::manoeuvring(t - 1.5)) {
        mu_straight += mu;
        ++n_straight;
      }
    }
  }
  mu_manoeuvre /= n_manoeuvre;
  mu_straight /= n_straight;
  const double rmse_imm = std::sqrt(se_imm / n_se), rmse_cv = std::sqrt(se_cv / n_se);
  std::printf("mean P(current statistical): manoeuvring %.3f, straight %.3f; velocity RMSE in manoeuvres: IMM %.3f "
              "m/s, CV-only %.3f m/s\n",
              mu_manoeuvre, mu_straight, rmse_imm, rmse_cv);
  EXPECT_GT(mu_manoeuvre, 0.5);
  EXPECT_LT(mu_straight, 0.3);
  EXPECT_GT(mu_manoeuvre, 2.0 * mu_straight);
  EXPECT_LT(rmse_imm, rmse_cv);
}

// The EKF measurement: range and azimuth from a moving observer, on the same hybrid truth.
TEST(ImmEkf, RangeBearingUpdatesAreConsistent) {
  const ImmParams params;
  const int runs = 50, steps = 300;
  const Mat2 R_rb = Vec2(0.3 * 0.3, std::pow(deg_to_rad(2.0), 2)).asDiagonal();
  std::vector<double> anees(steps, 0.0);
  double final_err = 0, cross_range_sigma = 0;
  for (int run = 0; run < runs; ++run) {
    ModelTruth truth{params, Rng(static_cast<uint64_t>(run), "imm_rb_truth")};
    Rng noise(static_cast<uint64_t>(run), "imm_rb_noise");
    truth.x.head<4>() << 8, 3, 1.0, -0.6;
    auto f = ImmEkf::create(params);
    ASSERT_TRUE(f.ok());
    StateMat P0 = StateMat::Zero();
    P0.diagonal() << 1, 1, 4, 4, 1, 1;
    StateVec x0 = truth.x;
    x0.head<2>() += Vec2(noise.normal(), noise.normal());
    x0.segment<2>(2) += 2.0 * Vec2(noise.normal(), noise.normal());
    ASSERT_TRUE(f->initialize(Timestamp::from_seconds(0.0), x0, P0).ok());
    for (int k = 1; k < steps; ++k) {
      const double t = k * kDt;
      truth.step();
      const Vec2 p = truth.x.head<2>();
      const Vec2 observer(2.0 * std::sin(0.1 * t), 0.5 * t);
      const Vec2 rel = p - observer;
      RangeBearingMeasurement z;
      z.t = Timestamp::from_seconds(t);
      z.p_world_observer_m = observer;
      z.range_m = rel.norm() + noise.normal(0.0, std::sqrt(R_rb(0, 0)));
      z.azimuth_rad = wrap_angle(std::atan2(rel.y(), rel.x()) + noise.normal(0.0, std::sqrt(R_rb(1, 1))));
      z.covariance = R_rb;
      const Status s = f->update(z);
      ASSERT_TRUE(s.ok()) << s.error().message;
      const TargetEstimate e = f->estimate();
      const Eigen::Vector4d err = (truth.x - e.x).head<4>();
      anees[k] += nees(err, e.P.topLeftCorner<4, 4>()) / runs;
      if (k == steps - 1) {
        final_err += (p - e.p_world_m()).norm() / runs;
        cross_range_sigma += rel.norm() * std::sqrt(R_rb(1, 1)) / runs;
      }
    }
  }
  double mean = 0;
  for (int k = 1; k < steps; ++k) mean += anees[k] / (steps - 1);
  std::printf("range-bearing IMM-EKF: ANEES %.3f, final position error %.3f m (one measurement's cross-range "
              "sigma %.3f m)\n",
              mean, final_err, cross_range_sigma);
  EXPECT_TRUE(anees_interval(4, runs, 0.95).contains(mean)) << mean;
  EXPECT_LT(final_err, 0.5 * cross_range_sigma);
}

TEST(ImmEkf, PredictWhileLostAndPredictedDoesNotChangeTheFilter) {
  auto f = ImmEkf::create(ImmParams{});
  ASSERT_TRUE(f.ok());
  StateVec x = StateVec::Zero();
  x << 0, 0, 1.0, 2.0, 0, 0;
  ASSERT_TRUE(f->initialize(Timestamp::from_seconds(1.0), x, StateMat::Identity() * 0.01).ok());
  auto ahead = f->predicted(Timestamp::from_seconds(3.0));
  ASSERT_TRUE(ahead.ok());
  EXPECT_NEAR(ahead->p_world_m().x(), 2.0, 1e-9);
  EXPECT_NEAR(ahead->p_world_m().y(), 4.0, 1e-9);
  EXPECT_EQ(f->estimate().t, Timestamp::from_seconds(1.0));
  ASSERT_TRUE(f->predict(Timestamp::from_seconds(3.0)).ok());
  const TargetEstimate e = f->estimate();
  EXPECT_NEAR((e.p_world_m() - ahead->p_world_m()).norm(), 0.0, 1e-12);
  EXPECT_GT(e.P(0, 0), 0.01);  // uncertainty grows while no measurement comes
  EXPECT_NEAR(e.model_probability[0] + e.model_probability[1], 1.0, 1e-12);
}

TEST(ImmEkf, RejectsBadCallsWithClearErrors) {
  ImmParams bad;
  bad.initial_cs_probability = 1.0;
  EXPECT_FALSE(ImmEkf::create(bad).ok());

  auto f = ImmEkf::create(ImmParams{});
  ASSERT_TRUE(f.ok());
  PositionMeasurement z{Timestamp::from_seconds(2.0), Vec2(1, 1), Mat2::Identity()};
  auto s = f->update(z);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kFailedPrecondition);

  ASSERT_TRUE(f->initialize(z).ok());
  z.t = Timestamp::from_seconds(1.0);
  s = f->update(z);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("out of order"), std::string::npos);

  z.t = Timestamp::from_seconds(2.1);
  z.covariance_m2 << 1, 0, 0, -1;
  s = f->update(z);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("positive definite"), std::string::npos);

  z.covariance_m2 = Mat2::Identity();
  z.t = Timestamp::from_seconds(100.0);
  s = f->update(z);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("max_gap_s"), std::string::npos);
  // A failed update leaves the filter as it was.
  EXPECT_EQ(f->estimate().t, Timestamp::from_seconds(2.0));
}

// Geolocation -> measurement -> filter, end to end for one observation.
TEST(ImmEkf, TakesLocatedTargetsAsMeasurements) {
  const PinholeCamera cam = PinholeCamera::from_hfov(640, 360, deg_to_rad(90.0));
  GeolocationInput in;
  in.uv_px = Vec2(cam.intrinsics().cx_px, cam.intrinsics().cy_px);
  in.gimbal = GimbalAngles{0.0, pitch_from_off_nadir(deg_to_rad(45.0))};
  in.R_world_base = rotation_from_ypr(kPi / 2, 0.0, 0.0);  // facing east
  in.altitude_m = 5.0;
  auto rel = locate_target(cam, in);
  ASSERT_TRUE(rel.ok());
  auto R = horizontal_covariance(cam, in, GeolocationNoise{});
  ASSERT_TRUE(R.ok());
  const PositionMeasurement z =
      make_position_measurement(Timestamp::from_seconds(1.0), Vec3(10, 20, -5), *rel, *R, Mat2::Identity() * 0.25);
  EXPECT_NEAR((z.p_world_m - Vec2(10, 25)).norm(), 0.0, 1e-9);  // 5 m east of the vehicle
  EXPECT_NEAR(z.covariance_m2(0, 0), (*R)(0, 0) + 0.25, 1e-12);
  auto f = ImmEkf::create(ImmParams{});
  ASSERT_TRUE(f.ok());
  ASSERT_TRUE(f->initialize(z).ok());
  EXPECT_NEAR((f->estimate().p_world_m() - z.p_world_m).norm(), 0.0, 1e-12);
}

TEST(ImmParams, LoadsThroughTheCoreLoader) {
  auto p = load_params<ImmParams>(YAML::Load("{cs: {max_accel_m_s2: 4.0}, cv_mean_sojourn_s: 8}"), "imm.yaml");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_DOUBLE_EQ(p->cs.max_accel_m_s2, 4.0);
  EXPECT_DOUBLE_EQ(p->cv_mean_sojourn_s, 8.0);
  auto bad = load_params<ImmParams>(YAML::Load("{cs: {maneuver_frequency_1_s: -1}}"), "imm.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("cs.maneuver_frequency_1_s"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::estimation
