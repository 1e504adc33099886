// Each vehicle model against the step response of its transfer function.
#include "skytrack/sim/vehicle.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

#include "step_response.hpp"

namespace skytrack::sim {
namespace {

using test::FactoredTf;
using test::step_response;

constexpr int64_t kMs = 1'000'000;

VehicleInitialState origin_hover() {
  VehicleInitialState s;
  s.n_m = 0.0;
  s.e_m = 0.0;
  s.altitude_m = 5.0;
  s.yaw_deg = 0.0;
  return s;
}

// ---------------------------------------------------------------------------------------------------
// AR.Drone, seed 001 eq. 1-4 (no delay, Ts = 40 ms).
TEST(ArDroneHuang, ChannelsMatchTransferFunctionStepResponses) {
  ArDroneVehicle v(ArDroneHuangParams{}, origin_hover());
  const double u = 0.3;
  v.set_native_input({-u, u, u, u});  // roll, pitch, climb, yaw rate
  const FactoredTf F_x{{0.76034}, {{0.0247, 0.3144, 1.0}}};
  const FactoredTf FG_x{{0.76034 * -15.945}, {{0.0247, 0.3144, 1.0}, {1.6583, 1.0}}};
  const FactoredTf F_y{{0.74113}, {{0.0215, 0.2935, 1.0}}};
  const FactoredTf FG_y{{0.74113 * 10.130}, {{0.0215, 0.2935, 1.0}, {1.0569, 1.0}}};
  const FactoredTf H_alt{{0.879}, {{0.0619, 0.2608, 1.0}}};
  const FactoredTf H_yaw{{1.5203}, {{0.0359, 1.0}}};
  for (int k = 1; k <= 300; ++k) {
    v.advance(Duration(10 * kMs));  // 10 ms steps: samples at 40 ms, exact in between
    const double t = 0.01 * k;
    const ArDroneOutputs o = v.outputs();
    EXPECT_NEAR(o.pitch_rad, u * step_response(F_x, t), 1e-7) << t;
    EXPECT_NEAR(o.v_forward_m_s, u * step_response(FG_x, t), 1e-7) << t;
    EXPECT_NEAR(o.roll_rad, -u * step_response(F_y, t), 1e-7) << t;
    EXPECT_NEAR(o.v_right_m_s, -u * step_response(FG_y, t), 1e-7) << t;
    EXPECT_NEAR(o.climb_rate_m_s, u * step_response(H_alt, t), 1e-7) << t;
    EXPECT_NEAR(o.yaw_rate_rad_s, u * step_response(H_yaw, t), 1e-7) << t;
  }
  EXPECT_GT(v.state().altitude_m(), 5.0);
  // Positive pitch moves backwards (seed 001 II-B): facing north, the vehicle ends up south of its start.
  ArDroneVehicle w(ArDroneHuangParams{}, origin_hover());
  w.set_native_input({0.0, 0.2, 0.0, 0.0});
  for (int k = 0; k < 100; ++k) w.advance(Duration(20 * kMs));
  EXPECT_LT(w.state().T_world_body.translation().x(), -1.0);
  EXPECT_NEAR(w.state().T_world_body.translation().y(), 0.0, 1e-9);
}

// AR.Drone, seed 003 eq. 3.2-3.11 with Ts = 0.065 s and a 4-sample input delay.
TEST(ArDronePereira, ChannelsMatchDelayedTransferFunctionStepResponses) {
  ArDroneVehicle v(ArDronePereiraParams{}, origin_hover());
  ASSERT_DOUBLE_EQ(v.sample_time_s(), 0.065);
  ASSERT_EQ(v.delay_samples(), 4);
  const double u = 0.5;
  v.set_native_input({u, u, u, u});
  const double delay = 4 * 0.065;
  const FactoredTf roll{{1.483, 3.524}, {{1.0, 4.268, 12.69}}};
  const FactoredTf roll_v{{1.483 * 4.774, 3.524 * 4.774}, {{1.0, 4.268, 12.69}, {1.0, 0.4596}}};
  const FactoredTf pitch{{2.514, 4.866}, {{1.0, 3.978, 11.92}}};
  const FactoredTf pitch_u{{2.514 * -6.154, 4.866 * -6.154}, {{1.0, 3.978, 11.92}, {1.0, 0.665}}};
  const FactoredTf yaw{{1.265}, {{1.0, 0.0059}}};
  const FactoredTf climb_rate{{0.1526, 5.153}, {{1.0, 5.82}}};
  // Altitude (0.1526 s + 5.153)/(s (s + 5.82)): the step response is A t + B + C e^{-a t}.
  const double K = 0.1526, z = 5.153 / 0.1526, a = 5.82;
  const double A = K * z / a, C = K * (z - a) / (a * a);
  for (int k = 1; k <= 600; ++k) {
    v.advance(Duration(5 * kMs));
    const double t = 0.005 * k;
    const double td = t - delay;
    const ArDroneOutputs o = v.outputs();
    EXPECT_NEAR(o.roll_rad, u * step_response(roll, td), 1e-7) << t;
    EXPECT_NEAR(o.v_right_m_s, u * step_response(roll_v, td), 1e-7) << t;
    EXPECT_NEAR(o.pitch_rad, u * step_response(pitch, td), 1e-7) << t;
    EXPECT_NEAR(o.v_forward_m_s, u * step_response(pitch_u, td), 1e-7) << t;
    EXPECT_NEAR(o.yaw_rad, wrap_angle(u * step_response(yaw, td)), 1e-7) << t;
    const double alt = td > 0 ? A * td - C + C * std::exp(-a * td) : 0.0;
    EXPECT_NEAR(o.altitude_m - 5.0, u * alt, 1e-7) << t;
    if (td > 1e-9) {
      EXPECT_NEAR(o.climb_rate_m_s, u * step_response(climb_rate, td), 1e-7) << t;
    }
  }
}

// At its sample instants the model is the discrete system x_{k+1} = Ad x_k + Bd u_{k-4}.
TEST(ArDronePereira, EqualsDiscreteStateSpaceAtSamples) {
  ArDroneVehicle v(ArDronePereiraParams{}, origin_hover());
  const auto ss = to_state_space(ArDroneVehicle::pereira_channels().pitch * ArDroneVehicle::pereira_channels().pitch_to_vx);
  ASSERT_TRUE(ss.ok());
  const DiscreteStateSpace d = discretize_zoh(*ss, 0.065, 4);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(d.Ad.rows());
  std::vector<double> inputs;
  for (int k = 0; k < 120; ++k) {
    const double u = std::sin(0.2 * k) * 0.8;  // a changing command, sampled every Ts
    inputs.push_back(u);
    v.set_native_input({0.0, u, 0.0, 0.0});
    v.advance(Duration(65 * kMs));
    const double u_delayed = k >= d.delay_samples ? inputs[static_cast<std::size_t>(k - d.delay_samples)] : 0.0;
    x = d.Ad * x + d.Bd * u_delayed;
    EXPECT_NEAR(v.outputs().v_forward_m_s, d.C.dot(x), 1e-9) << k;
  }
}

TEST(ArDrone, VelocityLoopsReachSetPoints) {
  for (const bool pereira : {false, true}) {
    std::unique_ptr<Vehicle> v = pereira ? std::unique_ptr<Vehicle>(new ArDroneVehicle(ArDronePereiraParams{}, origin_hover()))
                                         : std::unique_ptr<Vehicle>(new ArDroneVehicle(ArDroneHuangParams{}, origin_hover()));
    VehicleCommand cmd;
    cmd.velocity_m_s = Vec3(1.0, -0.5, 0.0);
    cmd.altitude_m = 5.0;
    v->set_command(cmd);
    double peak = 0.0;
    for (int k = 0; k < 1500; ++k) {  // 15 s
      v->advance(Duration(10 * kMs));
      peak = std::max(peak, v->state().v_heading_m_s().x());
    }
    const Vec3 vh = v->state().v_heading_m_s();
    EXPECT_NEAR(vh.x(), 1.0, 0.03) << v->name();
    EXPECT_NEAR(vh.y(), -0.5, 0.03) << v->name();
    EXPECT_LT(peak, 1.25) << v->name();  // bounded overshoot
    EXPECT_NEAR(v->state().altitude_m(), 5.0, 0.05) << v->name();
  }
}

// ---------------------------------------------------------------------------------------------------
// Point mass: first-order velocity response, exact; acceleration, speed and yaw-rate limits of seed 000.
TEST(PointMass, UnsaturatedStepIsFirstOrder) {
  PointMassParams p;
  PointMassVehicle v(p, origin_hover());
  VehicleCommand cmd;
  cmd.velocity_m_s = Vec3(0.8, 0.0, 0.0);  // 0.8 / 0.4 = 2 m/s^2 < a_max
  cmd.frame = VelocityFrame::kWorld;
  v.set_command(cmd);
  for (int k = 1; k <= 100; ++k) {
    v.advance(Duration(33 * kMs));
    const double t = 0.033 * k, tau = p.velocity_time_constant_s;
    EXPECT_NEAR(v.state().v_world_m_s.x(), 0.8 * (1.0 - std::exp(-t / tau)), 1e-12);
    EXPECT_NEAR(v.state().T_world_body.translation().x(), 0.8 * (t - tau * (1.0 - std::exp(-t / tau))), 1e-9);
  }
}

TEST(PointMass, SaturatedStepRampsAtAccelerationLimitThenSettles) {
  PointMassParams p;
  PointMassVehicle v(p, origin_hover());
  VehicleCommand cmd;
  cmd.velocity_m_s = Vec3(0.0, 5.0, 0.0);
  cmd.frame = VelocityFrame::kWorld;
  v.set_command(cmd);
  // Saturated until |e| = a tau = 1.2 m/s, i.e. for (5 - 1.2) / 3 = 1.2667 s.
  const double t_sat = (5.0 - p.accel_max_m_s2 * p.velocity_time_constant_s) / p.accel_max_m_s2;
  double t = 0.0;
  for (int k = 0; k < 300; ++k) {
    v.advance(Duration(10 * kMs));
    t += 0.01;
    const double expect = t <= t_sat ? p.accel_max_m_s2 * t
                                     : 5.0 - 1.2 * std::exp(-(t - t_sat) / p.velocity_time_constant_s);
    EXPECT_NEAR(v.state().v_world_m_s.y(), expect, 1e-9) << t;
    EXPECT_LE(v.state().a_world_m_s2.norm(), p.accel_max_m_s2 + 1e-9);
  }
}

TEST(PointMass, SpeedAndYawRateLimitsOfSeed000) {
  PointMassVehicle v(PointMassParams{}, origin_hover());
  VehicleCommand cmd;
  cmd.velocity_m_s = Vec3(20.0, 10.0, 0.0);
  cmd.frame = VelocityFrame::kWorld;
  cmd.yaw_rate_rad_s = deg_to_rad(400.0);
  v.set_command(cmd);
  for (int k = 0; k < 1000; ++k) v.advance(Duration(10 * kMs));
  EXPECT_NEAR(v.state().v_world_m_s.head<2>().norm(), 6.0, 1e-6);         // 6 m/s
  EXPECT_NEAR(v.state().omega_body_rad_s.norm(), deg_to_rad(90.0), 1e-6);  // 90 deg/s
}

TEST(PointMass, HeadingFrameVelocityTurnsWithTheVehicle) {
  PointMassVehicle v(PointMassParams{}, origin_hover());
  VehicleCommand cmd;
  cmd.velocity_m_s = Vec3(1.0, 0.0, 0.0);  // forward
  cmd.yaw_rate_rad_s = deg_to_rad(20.0);   // 1 m/s * 0.35 rad/s: well inside the acceleration limit
  v.set_command(cmd);
  for (int k = 0; k < 500; ++k) v.advance(Duration(10 * kMs));
  const double yaw = v.state().ypr_rad().x();
  EXPECT_NEAR(yaw, deg_to_rad(100.0), deg_to_rad(3.0));
  EXPECT_NEAR(std::atan2(v.state().v_world_m_s.y(), v.state().v_world_m_s.x()), yaw, deg_to_rad(10.0));
  // A heading-frame velocity of a turning vehicle keeps the speed.
  EXPECT_NEAR(v.state().v_world_m_s.norm(), 1.0, 0.01);
}

TEST(PointMass, HoldsAltitude) {
  PointMassVehicle v(PointMassParams{}, origin_hover());
  VehicleCommand cmd;
  cmd.altitude_m = 8.0;
  v.set_command(cmd);
  for (int k = 0; k < 2000; ++k) v.advance(Duration(10 * kMs));
  EXPECT_NEAR(v.state().altitude_m(), 8.0, 1e-3);
}

// ---------------------------------------------------------------------------------------------------
// 6-DoF quadrotor: a small velocity step against the transfer function of its linearisation about hover,
// written here from the physics (states v, integral, pitch, pitch rate, torque).
TEST(Quadrotor, SmallForwardStepMatchesLinearisedTransferFunction) {
  QuadrotorParams p;
  QuadrotorVehicle v(p, origin_hover());
  const double g = kGravity_m_s2, m = p.mass_kg, c = p.drag_n_s_m, J = p.inertia_yy_kg_m2;
  const double Kv = p.velocity_gain_1_s, Ki = p.velocity_integral_gain_1_s2, Kr = p.attitude_gain_1_s;
  const double Kw = p.rate_gain_1_s, tm = p.motor_time_constant_s;
  // a_des = Kv (u - v) + Ki i + (c/m) v; theta_d = -a_des / g; omega_cmd = -Kr (theta - theta_d);
  // dtau/dt = (J Kw (omega_cmd - q) - tau) / tm; dq/dt = tau / J; dtheta/dt = q; dv/dt = -g theta - (c/m) v.
  Eigen::Matrix<double, 5, 5> A = Eigen::Matrix<double, 5, 5>::Zero();  // x = [v, i, theta, q, tau]
  Eigen::Matrix<double, 5, 1> B = Eigen::Matrix<double, 5, 1>::Zero();
  A(0, 0) = -c / m;
  A(0, 2) = -g;
  A(1, 0) = -1.0;
  B(1) = 1.0;
  // omega_cmd = -Kr theta - (Kr / g) (Kv (u - v) + Ki i + (c/m) v)
  const Eigen::Matrix<double, 1, 5> w_cmd_x = (Eigen::Matrix<double, 1, 5>() << Kr / g * (Kv - c / m), -Kr / g * Ki, -Kr, 0, 0).finished();
  const double w_cmd_u = -Kr / g * Kv;
  A.row(4) = (J * Kw / tm) * w_cmd_x;
  A(4, 3) -= J * Kw / tm;
  A(4, 4) -= 1.0 / tm;
  B(4) = (J * Kw / tm) * w_cmd_u;
  A(3, 4) = 1.0 / J;
  A(2, 3) = 1.0;

  const double step = 0.05;
  VehicleCommand cmd;
  cmd.velocity_m_s = Vec3(step, 0.0, 0.0);
  v.set_command(cmd);
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  M.topLeftCorner<5, 5>() = A;
  M.topRightCorner<5, 1>() = B;
  for (int k = 1; k <= 200; ++k) {
    v.advance(Duration(20 * kMs));
    const double t = 0.02 * k;
    const Eigen::Matrix<double, 6, 6> E = (M * t).exp();
    const Eigen::Matrix<double, 5, 1> x = E.topRightCorner<5, 1>() * step;
    EXPECT_NEAR(v.state().v_world_m_s.x(), x(0), 0.01 * step) << t;
    EXPECT_NEAR(v.state().ypr_rad().y(), x(2), 1e-4) << t;
  }
}

TEST(Quadrotor, YawRateStepMatchesLinearisedTransferFunction) {
  QuadrotorParams p;
  QuadrotorVehicle v(p, origin_hover());
  const double J = p.inertia_zz_kg_m2, Ky = p.yaw_gain_1_s, Kw = p.rate_gain_1_s, tm = p.motor_time_constant_s;
  // x = [psi, psi_sp, r, tau]; omega_cmd = -Ky (psi - psi_sp) + u.
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d B = Eigen::Vector4d::Zero();
  A(0, 2) = 1.0;
  B(1) = 1.0;
  A(2, 3) = 1.0 / J;
  A(3, 0) = -J * Kw * Ky / tm;
  A(3, 1) = J * Kw * Ky / tm;
  A(3, 2) = -J * Kw / tm;
  A(3, 3) = -1.0 / tm;
  B(3) = J * Kw / tm;
  const double step = 0.3;
  VehicleCommand cmd;
  cmd.yaw_rate_rad_s = step;
  v.set_command(cmd);
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  M.topLeftCorner<4, 4>() = A;
  M.topRightCorner<4, 1>() = B;
  for (int k = 1; k <= 100; ++k) {
    v.advance(Duration(10 * kMs));
    const double t = 0.01 * k;
    const Eigen::Vector4d x = (M * t).exp().topRightCorner<4, 1>() * step;
    EXPECT_NEAR(v.state().omega_body_rad_s.z(), x(2), 0.005 * step) << t;
  }
}

TEST(Quadrotor, LargeStepRespectsLimitsAndSettles) {
  QuadrotorParams p;
  QuadrotorVehicle v(p, origin_hover());
  VehicleCommand cmd;
  cmd.velocity_m_s = Vec3(10.0, 0.0, 0.0);  // clamped to 6 m/s
  cmd.altitude_m = 5.0;
  v.set_command(cmd);
  double max_tilt = 0.0;
  for (int k = 0; k < 1000; ++k) {
    v.advance(Duration(10 * kMs));
    const Vec3 z_body = v.state().T_world_body.rotation_matrix().col(2);
    max_tilt = std::max(max_tilt, std::acos(std::clamp(z_body.z(), -1.0, 1.0)));
  }
  EXPECT_NEAR(v.state().v_world_m_s.x(), 6.0, 0.05);
  EXPECT_NEAR(v.state().altitude_m(), 5.0, 0.1);
  EXPECT_LE(max_tilt, deg_to_rad(p.tilt_max_deg) + deg_to_rad(2.0));
  EXPECT_GT(max_tilt, deg_to_rad(10.0));
}

TEST(Quadrotor, HoversInPlace) {
  QuadrotorVehicle v(QuadrotorParams{}, origin_hover());
  v.set_command(VehicleCommand{});
  for (int k = 0; k < 500; ++k) v.advance(Duration(10 * kMs));
  EXPECT_LT(v.state().T_world_body.translation().head<2>().norm(), 1e-6);
  EXPECT_NEAR(v.state().altitude_m(), 5.0, 1e-6);
}

TEST(Vehicles, FactoryMakesEveryModel) {
  for (auto m : {VehicleModel::kPointMass, VehicleModel::kQuadrotor, VehicleModel::kArDroneHuang, VehicleModel::kArDronePereira}) {
    VehicleParams p;
    p.model = m;
    auto v = make_vehicle(p);
    ASSERT_NE(v, nullptr);
    EXPECT_NEAR(v->state().altitude_m(), p.initial.altitude_m, 1e-12) << v->name();
  }
}

}  // namespace
}  // namespace skytrack::sim
