// Gimbal PD with the constant-acceleration image prediction (seed 000 eq. 5-6).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>

#include "skytrack/control/gimbal_controller.hpp"
#include "skytrack/core/random.hpp"

namespace skytrack::control {
namespace {

constexpr double kFrameS = 1.0 / 30.0;  // seed 000: 30 Hz video

TEST(ImagePredictor, EquationSixIsExactOnConstantAcceleration) {
  const double u0 = 100, v0 = 40, a = -60;  // px, px/s, px/s^2
  auto u_at = [&](double t) { return u0 + v0 * t + 0.5 * a * t * t; };
  ImagePredictor p;
  for (int k = 0; k <= 8; ++k) p.push(Timestamp::from_seconds(k * kFrameS), u_at(k * kFrameS));
  const auto s = p.state();
  ASSERT_TRUE(s.has_value());
  const double tk = 8 * kFrameS;
  EXPECT_NEAR(s->acceleration, a, 1e-6);           // the printed 4 dt^2 divisor would give a / 2
  EXPECT_NEAR(s->rate, v0 + a * tk, 1e-6);         // velocity at frame k
  EXPECT_NEAR(*p.predict(kFrameS), u_at(tk + kFrameS), 1e-6);  // eq. 5: u(k+1)

  // Literal eq. 6 velocity: the centred difference, i.e. the velocity at frame k - 2.5.
  ImagePredictorParams literal;
  literal.velocity_at_current_frame = false;
  ImagePredictor q(literal);
  for (int k = 0; k <= 8; ++k) q.push(Timestamp::from_seconds(k * kFrameS), u_at(k * kFrameS));
  EXPECT_NEAR(q.state()->rate, v0 + a * (tk - 2.5 * kFrameS), 1e-6);
}

TEST(ImagePredictor, DroppedFramesUseTheTrueTimestamps) {
  auto u_at = [](double t) { return 10 + 25 * t + 0.5 * 80 * t * t; };
  ImagePredictor p;
  for (int k : {0, 1, 2, 4, 5, 7}) p.push(Timestamp::from_seconds(k * kFrameS), u_at(k * kFrameS));
  const auto s = p.state();
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->acceleration, 80, 1e-4);  // timestamps are rounded to ns
  EXPECT_NEAR(s->rate, 25 + 80 * 7 * kFrameS, 1e-5);
  // A long gap or a repeated stamp restarts the history.
  p.push(Timestamp::from_seconds(2.0), 5.0);
  EXPECT_EQ(p.size(), 1u);
  p.push(Timestamp::from_seconds(2.0), 6.0);
  EXPECT_EQ(p.size(), 1u);
  EXPECT_DOUBLE_EQ(*p.predict(1.0), 6.0);
}

// Closed loop: a level vehicle 5 m up, a gimbal integrating the commanded rates (with its limits),
// a 30 Hz camera whose frames reach the controller `latency_frames` after capture, and a target
// walking on the ground. Returns the RMS angle between the optical axis and the target after `settle_s`.
struct LoopResult {
  double rms_error_deg = 0.0;
  double final_error_deg = 0.0;
  double max_error_deg = 0.0;
};
template <class TargetFn>
LoopResult run_loop(const GimbalPdParams& params, TargetFn target_at, double duration_s, double settle_s,
                    int latency_frames, double pixel_noise_px = 0.0) {
  const PinholeCamera cam = PinholeCamera::from_hfov(640, 360, deg_to_rad(90.0));
  auto ctrl = GimbalPdController::create(params, cam);
  EXPECT_TRUE(ctrl.ok());
  Rng rng(1, "gimbal_noise");
  const Vec3 p_body(0, 0, -5.0);  // world NED, level vehicle, ground at z = 0
  GimbalAngles g{0.0, estimation::pitch_from_off_nadir(deg_to_rad(50.0))};
  GimbalCommand cmd;
  std::deque<GimbalMeasurement> pipeline;
  const int substeps = 10;
  const int frames = static_cast<int>(duration_s / kFrameS);
  double se = 0.0;
  int n = 0;
  LoopResult r;
  auto pointing_error = [&](double t) {
    const Vec3 to_target = (target_at(t) - p_body).normalized();
    const Vec3 axis = estimation::R_base_cam(g) * Vec3::UnitZ();
    return rad_to_deg(std::acos(std::clamp(axis.dot(to_target), -1.0, 1.0)));
  };
  for (int k = 0; k < frames; ++k) {
    const double t = k * kFrameS;
    // Capture.
    const Vec3 p_cam = estimation::R_base_cam(g).transpose() * (target_at(t) - p_body);
    auto uv = cam.project(p_cam);
    if (uv) {
      *uv += Vec2(rng.normal(0, pixel_noise_px), rng.normal(0, pixel_noise_px));
      pipeline.push_back(GimbalMeasurement{Timestamp::from_seconds(t), *uv, g});
    }
    // Delivery after the latency; the command then acts until the next frame.
    if (!pipeline.empty() && pipeline.size() > static_cast<std::size_t>(latency_frames)) {
      cmd = ctrl->update(pipeline.front(), Timestamp::from_seconds(t), g);
      pipeline.pop_front();
    }
    for (int i = 0; i < substeps; ++i) {
      g.yaw_rad += cmd.yaw_rate_rad_s * kFrameS / substeps;
      g.pitch_rad += cmd.pitch_rate_rad_s * kFrameS / substeps;
      const double e = pointing_error(t + (i + 1) * kFrameS / substeps);
      if (t >= settle_s) {
        se += e * e;
        ++n;
        r.max_error_deg = std::max(r.max_error_deg, e);
      }
    }
  }
  r.rms_error_deg = std::sqrt(se / std::max(n, 1));
  r.final_error_deg = pointing_error(frames * kFrameS);
  return r;
}

const GimbalPrediction kAllModes[] = {GimbalPrediction::kNone, GimbalPrediction::kImagePlane,
                                      GimbalPrediction::kLineOfSight};

TEST(GimbalPd, ConvergesOnAStillTargetOffCentre) {
  const auto still = [](double) { return Vec3(6.0, 3.0, 0.0); };  // ~20 deg off the initial axis
  for (GimbalPrediction mode : kAllModes)
    for (int latency : {0, 2}) {
      GimbalPdParams p;
      p.prediction = mode;
      const LoopResult r = run_loop(p, still, 4.0, 3.0, latency);
      EXPECT_LT(r.final_error_deg, 0.01) << "mode " << static_cast<int>(mode) << " latency " << latency;
    }
}

// A target walking a weaving path past the vehicle (up to ~2.5 m/s, changing direction), 0.5 px
// tracker noise. The paper's image-plane forecast leaves the steady lag as it is (the pixel track is
// nearly still while the gimbal keeps up); the same forecast on the line of sight with its rate fed
// forward removes most of it, with or without two frames of tracker latency.
TEST(GimbalPd, PredictionReducesLagOnAManoeuvringTarget) {
  const auto walker = [](double t) {
    return Vec3(6.0 + 1.5 * std::sin(0.9 * t), -6.0 + 1.2 * t + 1.0 * std::sin(1.7 * t), 0.0);
  };
  for (int latency : {0, 2}) {
    LoopResult r[3];
    for (int i = 0; i < 3; ++i) {
      GimbalPdParams p;
      p.prediction = kAllModes[i];
      r[i] = run_loop(p, walker, 10.0, 1.0, latency, 0.5);
    }
    std::printf("latency %d frames: RMS pointing error: plain PD %.3f deg, image-plane forecast %.3f deg, "
                "line-of-sight forecast %.3f deg (max %.3f / %.3f / %.3f)\n",
                latency, r[0].rms_error_deg, r[1].rms_error_deg, r[2].rms_error_deg, r[0].max_error_deg,
                r[1].max_error_deg, r[2].max_error_deg);
    EXPECT_LE(r[1].rms_error_deg, r[0].rms_error_deg) << "latency " << latency;
    EXPECT_LT(r[2].rms_error_deg, 0.4 * r[0].rms_error_deg) << "latency " << latency;
  }
}

TEST(GimbalPd, RespectsRateAndTiltLimits) {
  const PinholeCamera cam = PinholeCamera::from_hfov(640, 360, deg_to_rad(90.0));
  GimbalPdParams p;
  p.kp_1_s = 20.0;
  auto ctrl = GimbalPdController::create(p, cam);
  ASSERT_TRUE(ctrl.ok());
  // Target at the image corner: the wanted rates exceed the limits.
  GimbalCommand c = ctrl->update(GimbalMeasurement{Timestamp{}, Vec2(639, 359), GimbalAngles{0.0, -0.5}});
  EXPECT_NEAR(std::abs(c.yaw_rate_rad_s), p.max_yaw_rate_rad_s(), 1e-12);
  EXPECT_NEAR(std::abs(c.pitch_rate_rad_s), p.max_pitch_rate_rad_s(), 1e-12);
  EXPECT_GT(c.yaw_rate_rad_s, 0.0);    // target to the right: yaw right
  EXPECT_LT(c.pitch_rate_rad_s, 0.0);  // target below: tilt down
  // At the nadir stop, a target further down gives no pitch rate.
  ctrl->reset();
  c = ctrl->update(GimbalMeasurement{Timestamp{}, Vec2(320, 300), GimbalAngles{0.0, deg_to_rad(-90.0)}});
  EXPECT_GE(c.pitch_rate_rad_s, 0.0);
  EXPECT_EQ(ctrl->hold().yaw_rate_rad_s, 0.0);
  // Bad parameters are refused with a message.
  GimbalPdParams bad;
  bad.min_pitch_deg = 40;
  auto r = GimbalPdController::create(bad, cam);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("min_pitch_deg"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::control
