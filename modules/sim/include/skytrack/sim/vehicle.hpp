#pragma once
// Vehicle models of the simulator, all behind one interface that takes what the onboard pipeline sends
// (velocity and yaw-rate set-points, optionally an altitude to hold) and gives the true state.
//
// Frames: world NED (x north, y east, z down, metres, origin on the ground), body FRD. The heading frame
// is the body frame with roll and pitch removed (x forward and y right, horizontal; z down): seed 000's
// following controller (eq. 11) outputs v_x, v_y in it. Yaw is positive clockwise seen from above.
//
// Models (each documented at its class):
//   point_mass       seed 000 section VI-D: rigid-body mass point, yaw rate 90 deg/s, speed 6 m/s
//   quadrotor        6-DoF rigid body with motor lag, drag and a velocity -> attitude -> rate cascade
//   ardrone_huang    seed 001 eq. 1-4 (Huang, Tan, Chen: identified AR.Drone transfer functions)
//   ardrone_pereira  seed 003 eq. 3.2-3.11 (Pereira: AR.Drone 2.0 simulator, Ts = 0.065 s, 4 Ts delay)

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/sim/lti.hpp"

namespace skytrack::sim {

constexpr double kGravity_m_s2 = 9.80665;

enum class VelocityFrame { kWorld, kHeading };

struct VehicleCommand {
  Vec3 velocity_m_s = Vec3::Zero();            // velocity set-point in `frame` (z down)
  VelocityFrame frame = VelocityFrame::kHeading;
  double yaw_rate_rad_s = 0.0;                 // yaw-rate set-point (positive clockwise from above)
  std::optional<double> altitude_m;            // when set: hold this height above ground (velocity z ignored)
};

struct VehicleState {
  Pose3 T_world_body;                        // attitude and position (NED / FRD)
  Vec3 v_world_m_s = Vec3::Zero();           // velocity in world NED
  Vec3 a_world_m_s2 = Vec3::Zero();          // kinematic acceleration in world NED (gravity excluded)
  Vec3 omega_body_rad_s = Vec3::Zero();      // angular velocity in body FRD

  [[nodiscard]] double altitude_m() const { return -T_world_body.translation().z(); }
  // (yaw, pitch, roll) in radians, Z-Y-X.
  [[nodiscard]] Vec3 ypr_rad() const { return ypr_from_rotation(T_world_body.rotation_matrix()); }
  // Velocity in the heading frame (forward, right, down).
  [[nodiscard]] Vec3 v_heading_m_s() const;
};

// Initial pose shared by every model.
struct VehicleInitialState {
  double n_m = -6.0;         // north position
  double e_m = 0.0;          // east position
  double altitude_m = 5.0;   // height above ground; 5 m: seed 000 VI-E flight altitude
  double yaw_deg = 0.0;      // heading
  template <class V>
  void visit(V& v) {
    v.field("n_m", n_m, -1e5, 1e5);
    v.field("e_m", e_m, -1e5, 1e5);
    v.field("altitude_m", altitude_m, 0.0, 1e4);
    v.field("yaw_deg", yaw_deg, -360.0, 360.0);
  }
};

class Vehicle {
 public:
  virtual ~Vehicle() = default;
  [[nodiscard]] virtual std::string_view name() const = 0;
  // Latches a command; it acts from now on (zero-order hold) until the next call.
  virtual void set_command(const VehicleCommand& command) = 0;
  // Advances the model by dt (any positive duration; models sub-step internally where they need to).
  virtual void advance(Duration dt) = 0;
  [[nodiscard]] virtual VehicleState state() const = 0;
};

// Resolves a command into a world-frame velocity set-point, applying altitude hold with `altitude_gain`
// (1/s) and clamping the horizontal speed and the vertical speed.
Vec3 world_velocity_setpoint(const VehicleCommand& command, double yaw_rad, double altitude_m,
                             double altitude_gain_1_s, double speed_max_m_s, double vertical_speed_max_m_s);

// ---------------------------------------------------------------------------------------------------
// Point mass (seed 000 section VI-D): velocity follows its set-point as a first-order lag with an
// acceleration limit; yaw rate follows its set-point as a first-order lag. Both are integrated exactly
// (piecewise analytic) for any step. Roll and pitch are those a multirotor needs for the acceleration
// (tan(pitch) = -a_forward / g, tan(roll) = a_right / g), so attitude sensors see a plausible tilt.
struct PointMassParams {
  double speed_max_m_s = 6.0;                 // horizontal speed limit; seed 000 VI-D
  double yaw_rate_max_deg_s = 90.0;           // yaw-rate limit; seed 000 VI-D
  double accel_max_m_s2 = 3.0;                // acceleration limit (seed 000 V-B names a_max, no value: ours)
  double vertical_speed_max_m_s = 2.0;        // climb/descent limit (ours)
  double velocity_time_constant_s = 0.4;      // first-order velocity response (ours)
  double yaw_rate_time_constant_s = 0.1;      // first-order yaw-rate response (ours)
  double altitude_gain_1_s = 1.0;             // altitude hold: climb rate per metre of error (ours)
  template <class V>
  void visit(V& v) {
    v.field("speed_max_m_s", speed_max_m_s, 0.1, 50.0);
    v.field("yaw_rate_max_deg_s", yaw_rate_max_deg_s, 1.0, 720.0);
    v.field("accel_max_m_s2", accel_max_m_s2, 0.1, 50.0);
    v.field("vertical_speed_max_m_s", vertical_speed_max_m_s, 0.1, 20.0);
    v.field("velocity_time_constant_s", velocity_time_constant_s, 0.01, 10.0);
    v.field("yaw_rate_time_constant_s", yaw_rate_time_constant_s, 0.0, 10.0);
    v.field("altitude_gain_1_s", altitude_gain_1_s, 0.01, 20.0);
  }
};

class PointMassVehicle final : public Vehicle {
 public:
  PointMassVehicle(const PointMassParams& params, const VehicleInitialState& initial);
  [[nodiscard]] std::string_view name() const override { return "point_mass"; }
  void set_command(const VehicleCommand& command) override { command_ = command; }
  void advance(Duration dt) override;
  [[nodiscard]] VehicleState state() const override;

 private:
  void advance_s(double dt_s);
  PointMassParams p_;
  VehicleCommand command_{};
  Vec3 p_world_ = Vec3::Zero();
  Vec3 v_world_ = Vec3::Zero();
  Vec3 a_world_ = Vec3::Zero();
  double yaw_rad_ = 0.0;
  double yaw_rate_rad_s_ = 0.0;
};

// ---------------------------------------------------------------------------------------------------
// 6-DoF quadrotor: rigid body (mass, inertia), collective thrust along -z_body and body torques, each
// reaching its commanded value through a first-order motor lag, linear drag. The onboard controller is a
// continuous cascade evaluated inside the integrator (RK4): velocity PI (with drag feed-forward) ->
// desired thrust vector and yaw -> attitude P on SO(3) (Lee et al. 2010 error) -> body-rate P -> torques.
// Physical values are plausible for a DJI Matrice 100-class airframe (seed 000's platform), not identified.
struct QuadrotorParams {
  double mass_kg = 2.4;                        // take-off mass (ours, M100 class)
  double inertia_xx_kg_m2 = 0.06;              // body inertia (ours)
  double inertia_yy_kg_m2 = 0.06;
  double inertia_zz_kg_m2 = 0.11;
  double drag_n_s_m = 0.35;                    // linear drag coefficient per axis (ours)
  double motor_time_constant_s = 0.03;         // thrust/torque first-order lag (ours)
  double thrust_max_to_weight = 2.0;           // thrust limit / weight (ours)
  double tilt_max_deg = 35.0;                  // attitude limit of the velocity loop (ours)
  double speed_max_m_s = 6.0;                  // set-point clamp; seed 000 VI-D
  double yaw_rate_max_deg_s = 90.0;            // set-point clamp; seed 000 VI-D
  double vertical_speed_max_m_s = 2.0;         // set-point clamp (ours)
  double velocity_gain_1_s = 2.0;              // velocity loop P (ours)
  double velocity_integral_gain_1_s2 = 0.5;    // velocity loop I (ours)
  double velocity_integral_max_m_s = 2.0;      // anti-windup clamp of the velocity integral (ours)
  double attitude_gain_1_s = 8.0;              // roll/pitch angle -> rate P (ours)
  double yaw_gain_1_s = 4.0;                   // yaw angle -> rate P (ours)
  double rate_gain_1_s = 25.0;                 // body rate -> angular acceleration P (ours)
  double altitude_gain_1_s = 1.0;              // altitude hold (ours)
  double integration_step_s = 0.001;           // RK4 step (ours)
  template <class V>
  void visit(V& v) {
    v.field("mass_kg", mass_kg, 0.01, 100.0);
    v.field("inertia_xx_kg_m2", inertia_xx_kg_m2, 1e-5, 100.0);
    v.field("inertia_yy_kg_m2", inertia_yy_kg_m2, 1e-5, 100.0);
    v.field("inertia_zz_kg_m2", inertia_zz_kg_m2, 1e-5, 100.0);
    v.field("drag_n_s_m", drag_n_s_m, 0.0, 100.0);
    v.field("motor_time_constant_s", motor_time_constant_s, 0.001, 1.0);
    v.field("thrust_max_to_weight", thrust_max_to_weight, 1.05, 10.0);
    v.field("tilt_max_deg", tilt_max_deg, 1.0, 80.0);
    v.field("speed_max_m_s", speed_max_m_s, 0.1, 50.0);
    v.field("yaw_rate_max_deg_s", yaw_rate_max_deg_s, 1.0, 720.0);
    v.field("vertical_speed_max_m_s", vertical_speed_max_m_s, 0.1, 20.0);
    v.field("velocity_gain_1_s", velocity_gain_1_s, 0.0, 50.0);
    v.field("velocity_integral_gain_1_s2", velocity_integral_gain_1_s2, 0.0, 50.0);
    v.field("velocity_integral_max_m_s", velocity_integral_max_m_s, 0.0, 50.0);
    v.field("attitude_gain_1_s", attitude_gain_1_s, 0.1, 100.0);
    v.field("yaw_gain_1_s", yaw_gain_1_s, 0.1, 100.0);
    v.field("rate_gain_1_s", rate_gain_1_s, 0.1, 500.0);
    v.field("altitude_gain_1_s", altitude_gain_1_s, 0.01, 20.0);
    v.field("integration_step_s", integration_step_s, 1e-5, 0.01);
  }
};

class QuadrotorVehicle final : public Vehicle {
 public:
  // Full state of the closed-loop ODE (also used by tests that linearise it).
  struct State {
    Vec3 p_world = Vec3::Zero();
    Vec3 v_world = Vec3::Zero();
    Quat q_world_body = Quat::Identity();
    Vec3 omega_body = Vec3::Zero();
    double thrust_n = 0.0;                 // actual collective thrust
    Vec3 torque_nm = Vec3::Zero();         // actual body torque
    Vec3 velocity_integral = Vec3::Zero(); // integral of the velocity error (world)
    double yaw_sp_rad = 0.0;               // integrated yaw set-point
  };

  QuadrotorVehicle(const QuadrotorParams& params, const VehicleInitialState& initial);
  [[nodiscard]] std::string_view name() const override { return "quadrotor"; }
  void set_command(const VehicleCommand& command) override { command_ = command; }
  void advance(Duration dt) override;
  [[nodiscard]] VehicleState state() const override;
  [[nodiscard]] const State& full_state() const { return x_; }

 private:
  struct Derivative {
    Vec3 p, v, omega, torque, vi;
    Quat q;  // quaternion derivative stored as coefficients
    double thrust = 0.0, yaw_sp = 0.0;
  };
  Derivative derivative(const State& x) const;
  static State add(const State& x, const Derivative& d, double h);
  void rk4(double h);

  QuadrotorParams p_;
  VehicleCommand command_{};
  State x_{};
  Vec3 a_world_ = Vec3::Zero();
};

// ---------------------------------------------------------------------------------------------------
// Sampled LTI AR.Drone models. Each channel is a transfer function from a normalised command in [-1, 1]
// (the AR.Drone protocol's roll, pitch, vertical-speed and yaw-rate arguments) to an attitude, velocity,
// yaw or altitude output. The command is sampled every Ts (ZOH), delayed by `delay_samples` samples, and
// propagated exactly, so at the sample instants the model is the discrete system
// x_{k+1} = Ad x_k + Bd u_{k-d} of discretize_zoh() and between them the exact continuous response.
// Horizontal position integrates the heading-frame velocities rotated by the yaw.
// Velocity set-points reach the normalised commands through an inner velocity PI at Ts (seed 003 section
// 3.3.2 for the Pereira model; ours, tuned on the model, for the Huang model); yaw rate and climb rate
// use the inverse DC gain of their channel as feed-forward.
struct ArDroneHuangParams {
  double sample_time_s = 0.04;             // 25 Hz: seed 001 section II-B, control signals generated at 25 Hz
  int delay_samples = 0;                   // seed 001 states no delay
  double longitudinal_kp = -0.08;          // forward velocity PI (command per m/s); ours, seed 001 gives none
  double longitudinal_ki = -0.04;          // ours (negative: pitch > 0 moves backwards, eq. 1)
  double lateral_kp = 0.12;                // right velocity PI; ours
  double lateral_ki = 0.06;                // ours
  double speed_max_m_s = 6.0;              // set-point clamp; seed 000 VI-D
  double yaw_rate_max_deg_s = 90.0;        // set-point clamp; seed 000 VI-D
  double vertical_speed_max_m_s = 0.8;     // set-point clamp (0.879 m/s at full command, eq. 3)
  double altitude_gain_1_s = 1.0;          // altitude hold (ours)
  template <class V>
  void visit(V& v) {
    v.field("sample_time_s", sample_time_s, 0.001, 1.0);
    v.field("delay_samples", delay_samples, 0, 1000);
    v.field("longitudinal_kp", longitudinal_kp, -10.0, 10.0);
    v.field("longitudinal_ki", longitudinal_ki, -10.0, 10.0);
    v.field("lateral_kp", lateral_kp, -10.0, 10.0);
    v.field("lateral_ki", lateral_ki, -10.0, 10.0);
    v.field("speed_max_m_s", speed_max_m_s, 0.1, 50.0);
    v.field("yaw_rate_max_deg_s", yaw_rate_max_deg_s, 1.0, 720.0);
    v.field("vertical_speed_max_m_s", vertical_speed_max_m_s, 0.1, 20.0);
    v.field("altitude_gain_1_s", altitude_gain_1_s, 0.01, 20.0);
  }
};

struct ArDronePereiraParams {
  double sample_time_s = 0.065;            // seed 003 section 3.2.1, Ts = 0.065 s
  int delay_samples = 4;                   // seed 003 section 3.2.1, time delay 0.26 s = 4 Ts
  double longitudinal_kp = -0.222;         // seed 003 section 3.3.2, longitudinal velocity PI
  double longitudinal_ki = -0.204;
  double lateral_kp = 0.61;                // seed 003 section 3.3.2, lateral velocity PI
  double lateral_ki = 0.327;
  double speed_max_m_s = 3.0;              // set-point clamp (about 2.9-3.8 m/s at full tilt command, eq. 3.2/3.5)
  double yaw_rate_max_deg_s = 70.0;        // set-point clamp (1.265 rad/s at full command, eq. 3.8)
  double vertical_speed_max_m_s = 0.8;     // set-point clamp (0.885 m/s at full command, eq. 3.11)
  double altitude_gain_1_s = 0.93;         // seed 003 section 3.3.1, altitude P = 0.93
  template <class V>
  void visit(V& v) {
    v.field("sample_time_s", sample_time_s, 0.001, 1.0);
    v.field("delay_samples", delay_samples, 0, 1000);
    v.field("longitudinal_kp", longitudinal_kp, -10.0, 10.0);
    v.field("longitudinal_ki", longitudinal_ki, -10.0, 10.0);
    v.field("lateral_kp", lateral_kp, -10.0, 10.0);
    v.field("lateral_ki", lateral_ki, -10.0, 10.0);
    v.field("speed_max_m_s", speed_max_m_s, 0.1, 50.0);
    v.field("yaw_rate_max_deg_s", yaw_rate_max_deg_s, 1.0, 720.0);
    v.field("vertical_speed_max_m_s", vertical_speed_max_m_s, 0.1, 20.0);
    v.field("altitude_gain_1_s", altitude_gain_1_s, 0.01, 20.0);
  }
};

// The normalised AR.Drone inputs, each saturated to [-1, 1] (seed 003 section 3.2.1 saturation blocks).
struct ArDroneInput {
  double roll = 0.0;       // > 0: right side down, moves right
  double pitch = 0.0;      // > 0: nose up, moves backwards (seed 001 section II-B notes this sign)
  double climb = 0.0;      // > 0: climbs
  double yaw_rate = 0.0;   // > 0: turns clockwise seen from above
};

// Channel outputs of a model at the current time.
struct ArDroneOutputs {
  double roll_rad = 0.0, pitch_rad = 0.0;
  double v_forward_m_s = 0.0, v_right_m_s = 0.0, climb_rate_m_s = 0.0;
  double yaw_rad = 0.0, yaw_rate_rad_s = 0.0, altitude_m = 0.0;
};

class ArDroneVehicle final : public Vehicle {
 public:
  enum class Model { kHuang, kPereira };
  // The transfer functions of each model, as published.
  struct Channels {
    TransferFunction pitch;           // pitch command -> pitch angle (rad)
    TransferFunction pitch_to_vx;     // pitch angle -> forward velocity (m/s)
    TransferFunction roll;            // roll command -> roll angle (rad)
    TransferFunction roll_to_vy;      // roll angle -> right velocity (m/s)
    TransferFunction climb;           // climb command -> climb rate (Huang) or altitude (Pereira)
    bool climb_outputs_altitude = false;
    TransferFunction yaw;             // yaw-rate command -> yaw rate (Huang) or yaw angle (Pereira)
    bool yaw_outputs_angle = false;
  };
  static Channels huang_channels();    // seed 001 eq. 1-4
  static Channels pereira_channels();  // seed 003 eq. 3.2, 3.5, 3.8, 3.11

  ArDroneVehicle(const ArDroneHuangParams& params, const VehicleInitialState& initial);
  ArDroneVehicle(const ArDronePereiraParams& params, const VehicleInitialState& initial);

  [[nodiscard]] std::string_view name() const override {
    return model_ == Model::kHuang ? "ardrone_huang" : "ardrone_pereira";
  }
  // Velocity set-points through the inner velocity PI.
  void set_command(const VehicleCommand& command) override;
  // Direct normalised inputs (bypasses the velocity loop until the next set_command()).
  void set_native_input(const ArDroneInput& input);
  void advance(Duration dt) override;
  [[nodiscard]] VehicleState state() const override;
  [[nodiscard]] ArDroneOutputs outputs() const;
  [[nodiscard]] double sample_time_s() const { return Ts_s_; }
  [[nodiscard]] int delay_samples() const { return delay_; }

 private:
  struct Common {
    double Ts_s;
    int delay;
    double kp_fwd, ki_fwd, kp_right, ki_right;
    double speed_max, yaw_rate_max, vz_max, alt_gain;
  };
  ArDroneVehicle(Model model, const Common& c, const VehicleInitialState& initial);
  void sample();                            // at a sample instant: compute the command, shift the delay line
  void propagate(int64_t dt_ns);            // exact propagation with held inputs

  Model model_;
  Channels ch_;
  double Ts_s_;
  int64_t Ts_ns_;
  int delay_;
  Common c_;
  LtiBlock pitch_, pitch_to_vx_, roll_, roll_to_vy_, climb_, yaw_;
  std::vector<ArDroneInput> delay_line_;    // oldest first; front is applied
  std::optional<ArDroneInput> native_;
  VehicleCommand command_{};
  double vi_fwd_ = 0.0, vi_right_ = 0.0;    // velocity PI integrals
  int64_t t_ns_ = 0;                        // time since start
  int64_t next_sample_ns_ = 0;
  Vec2 p_ne_ = Vec2::Zero();
  double yaw0_rad_ = 0.0, alt0_m_ = 0.0, yaw_int_rad_ = 0.0, alt_int_m_ = 0.0;
  Vec3 a_world_ = Vec3::Zero();
};

// ---------------------------------------------------------------------------------------------------
enum class VehicleModel { kPointMass, kQuadrotor, kArDroneHuang, kArDronePereira };

struct VehicleParams {
  VehicleModel model = VehicleModel::kPointMass;  // seed 000 VI-D simulates a mass point
  VehicleInitialState initial;
  PointMassParams point_mass;
  QuadrotorParams quadrotor;
  ArDroneHuangParams ardrone_huang;
  ArDronePereiraParams ardrone_pereira;
  template <class V>
  void visit(V& v) {
    v.choice("model", model,
             {{"point_mass", VehicleModel::kPointMass},
              {"quadrotor", VehicleModel::kQuadrotor},
              {"ardrone_huang", VehicleModel::kArDroneHuang},
              {"ardrone_pereira", VehicleModel::kArDronePereira}});
    v.section("initial", initial);
    v.section("point_mass", point_mass);
    v.section("quadrotor", quadrotor);
    v.section("ardrone_huang", ardrone_huang);
    v.section("ardrone_pereira", ardrone_pereira);
  }
};

std::unique_ptr<Vehicle> make_vehicle(const VehicleParams& params);

}  // namespace skytrack::sim
