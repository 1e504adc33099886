# `skytrack sim --config` parameters (closed_loop::ClosedLoopParams): seed 000's switchable strategy exactly as
# the paper states it (V-B, eq. 7), without the two guards against chattering at the band edges
# (control/tracking_strategy.hpp; strategy_hysteresis.yaml has them). This is the default: the file names it, for
# comparisons that must not depend on the default. With the following law's set-point at the band's edge
# (E(d) = d_max, eq. 9) this rule switches between observing and following at almost every control step there;
# the onboard runner's set-point shaper keeps what the vehicle is sent smooth.
pipeline:
  follower:
    strategy:
      hysteresis_m: 0.0
      min_dwell_s: 0.0
