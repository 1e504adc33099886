#pragma once
// Gimbal controller of seed 000 section V-A: the target's image position is forecast one frame ahead
// with the constant-acceleration model (eq. 5), its velocity and acceleration taken from differences
// of the 4 previous frames (eq. 6), and a PD law turns the forecast error e = u(k+1) - u0 into gimbal
// yaw and pitch rates.
//
// Reconstructed parts (the extracted text of eq. 6 is garbled or inexact, see ImagePredictor):
//  - eq. 6's acceleration divides by 4 dt^2; for an exactly quadratic track the printed differences
//    equal 2 a dt^2, so the divisor must be 2 dt^2 to return a (tested).
//  - eq. 6's velocity (u(k-1) - u(k-3) + u(k-2) - u(k-4)) / (4 dt) is the velocity at frame k - 2.5;
//    under eq. 5's own constant-acceleration assumption the velocity at frame k is that plus
//    2.5 dt * udd. That shift is applied by default (velocity_at_current_frame).
//  - the paper gives the PD error in pixels; here the forecast pixel is turned into the yaw and
//    pitch the gimbal must move through to centre it (exact 2-axis geometry), so the gains are in
//    (rad/s)/rad and do not change with the lens or the pitch. Near the nadir a pixel offset in u
//    needs a yaw of offset / cos(pitch), which a pixel-gain PD would miss.
//
// Where the forecast is made (GimbalPrediction):
//  - kImagePlane is the paper's eq. 5-6 on the pixel track. The pixel track is the target's motion
//    minus the gimbal's own rotation, so while the gimbal keeps up it is nearly still: the forecast
//    helps in transients but cannot remove the steady lag of a PD behind a moving target (measured
//    in the tests).
//  - kLineOfSight (default, our extension) applies the same eq. 5-6 to the target's line of sight in
//    the gimbal base (body) frame, i.e. the pixel ray turned by the gimbal angles at capture, which
//    is the target's own motion. The forecast reaches over the frame's latency plus the paper's one
//    frame, the error is taken against the gimbal angles now, and the forecast line-of-sight rate is
//    fed forward; the PD then only corrects what the forecast misses.
//  - kNone is the plain PD on the latest measured error (the baseline).
#include <deque>
#include <optional>

#include "skytrack/core/camera.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/estimation/gimbal.hpp"

namespace skytrack::control {

using estimation::GimbalAngles;

struct ImagePredictorParams {
  bool velocity_at_current_frame = true;  // shift eq. 6's velocity from frame k-2.5 to frame k (see above)
  double max_interval_jitter = 0.2;  // frame intervals differing from their mean by more than this fraction
                                     // (drops, jitter) switch eq. 6 to a least-squares quadratic fit on the
                                     // true timestamps
  double max_gap_s = 0.5;            // a longer gap between frames restarts the history; s
  template <class V>
  void visit(V& v) {
    v.field("velocity_at_current_frame", velocity_at_current_frame);
    v.field("max_interval_jitter", max_interval_jitter, 0.0, 1.0);
    v.field("max_gap_s", max_gap_s, 1e-3, 100.0);
  }
};

// Eq. 5-6 on one image coordinate.
class ImagePredictor {
 public:
  explicit ImagePredictor(const ImagePredictorParams& params = {}) : params_(params) {}
  // Adds the measurement of frame k. Timestamps must increase; an older or equal one restarts.
  void push(Timestamp t, double value);
  void reset() { history_.clear(); }
  [[nodiscard]] std::size_t size() const { return history_.size(); }

  struct State {
    double value = 0.0;         // u(k), the latest measurement
    double rate = 0.0;          // udot(k), per second
    double acceleration = 0.0;  // uddot(k), per second^2
    double frame_interval_s = 0.0;  // mean interval of the frames used (the dt of eq. 5-6)
  };
  // Eq. 6 (with 5 frames: k and the 4 before); with fewer frames a first difference and no
  // acceleration; nullopt when empty.
  [[nodiscard]] std::optional<State> state() const;
  // Eq. 5: u(k) + udot h + uddot h^2 / 2 at horizon h seconds after frame k.
  [[nodiscard]] std::optional<double> predict(double horizon_s) const;

 private:
  ImagePredictorParams params_;
  std::deque<std::pair<Timestamp, double>> history_;  // newest at the back, at most 5
};

enum class GimbalPrediction { kNone, kImagePlane, kLineOfSight };

struct GimbalPdParams {
  double kp_1_s = 4.0;              // (rad/s) per rad of forecast pointing error (assumed; seed 000 gives none)
  double kd = 0.05;                 // (rad/s) per (rad/s) of error rate, i.e. seconds (assumed)
  GimbalPrediction prediction = GimbalPrediction::kLineOfSight;  // where eq. 5-6 forecast (see above)
  int prediction_horizon_frames = 1;  // forecast u(k + n); seed 000 eq. 5 uses n = 1
  bool los_rate_feedforward = true;   // kLineOfSight: add the forecast line-of-sight rate to the PD output
  double max_yaw_rate_deg_s = 180.0;  // gimbal pan rate limit; deg/s (assumed, typical 2-axis gimbal)
  double max_pitch_rate_deg_s = 120.0;  // gimbal tilt rate limit; deg/s (assumed, typical 2-axis gimbal)
  double min_pitch_deg = -90.0;     // tilt limit, straight down; deg
  double max_pitch_deg = 30.0;      // tilt limit, above the horizon; deg
  ImagePredictorParams predictor;
  [[nodiscard]] double max_yaw_rate_rad_s() const { return deg_to_rad(max_yaw_rate_deg_s); }
  [[nodiscard]] double max_pitch_rate_rad_s() const { return deg_to_rad(max_pitch_rate_deg_s); }
  template <class V>
  void visit(V& v) {
    v.field("kp_1_s", kp_1_s, 0.0, 1e3);
    v.field("kd", kd, 0.0, 1e3);
    v.choice("prediction", prediction,
             {{"none", GimbalPrediction::kNone},
              {"image_plane", GimbalPrediction::kImagePlane},
              {"line_of_sight", GimbalPrediction::kLineOfSight}});
    v.field("prediction_horizon_frames", prediction_horizon_frames, 0, 30);
    v.field("los_rate_feedforward", los_rate_feedforward);
    v.field("max_yaw_rate_deg_s", max_yaw_rate_deg_s, 0.0, 3600.0);
    v.field("max_pitch_rate_deg_s", max_pitch_rate_deg_s, 0.0, 3600.0);
    v.field("min_pitch_deg", min_pitch_deg, -180.0, 180.0);
    v.field("max_pitch_deg", max_pitch_deg, -180.0, 180.0);
    v.section("predictor", predictor);
  }
};

// One frame's measurement: the tracked target pixel and the gimbal angles, both at capture time.
struct GimbalMeasurement {
  Timestamp t;                     // capture time
  Vec2 uv_px{0, 0};
  GimbalAngles angles;             // gimbal angles at capture
};

struct GimbalCommand {
  double yaw_rate_rad_s = 0.0;    // gimbal yaw rate relative to the body
  double pitch_rate_rad_s = 0.0;  // gimbal pitch rate
  GimbalAngles error_rad;         // forecast pointing error the PD acts on
  Vec2 forecast_uv_px{0, 0};      // where the forecast puts the target in the image (eq. 5's u(k+1), v(k+1))
};

class GimbalPdController {
 public:
  // Checks the gains, limits and camera.
  static Result<GimbalPdController> create(const GimbalPdParams& params, const PinholeCamera& camera);

  // One frame, processed at once (no latency): forecast, pointing error, PD, rate and tilt limits.
  GimbalCommand update(const GimbalMeasurement& m) { return update(m, m.t, m.angles); }
  // One frame that reaches the controller at t_now (after the tracker's latency), when the gimbal
  // reads angles_now. kLineOfSight forecasts over the latency; the other modes use the capture angles.
  GimbalCommand update(const GimbalMeasurement& m, Timestamp t_now, const GimbalAngles& angles_now);
  // No measurement (target lost): hold the gimbal and forget the history.
  GimbalCommand hold();
  void reset();

 private:
  GimbalPdController(const GimbalPdParams& p, const PinholeCamera& c)
      : params_(p), camera_(c), u_(p.predictor), v_(p.predictor), los_yaw_(p.predictor), los_pitch_(p.predictor) {}

  GimbalPdParams params_;
  PinholeCamera camera_;
  ImagePredictor u_, v_;                 // kImagePlane: pixel tracks
  ImagePredictor los_yaw_, los_pitch_;   // kLineOfSight: line-of-sight angles (yaw unwrapped)
  bool have_previous_ = false;
  Timestamp t_prev_;
  GimbalAngles e_prev_;
};

}  // namespace skytrack::control
