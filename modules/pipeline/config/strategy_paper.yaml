# `skytrack sim --config` parameters (closed_loop::ClosedLoopParams): seed 000's switchable strategy exactly as
# the paper states it (V-B, eq. 7), without the two guards against chattering at the band edges that are the
# default since issue 13 (control/tracking_strategy.hpp: hysteresis_m 1.0, min_dwell_s 1.0). With the following
# law's set-point at the band's edge (E(d) = d_max, eq. 9) this rule switches between observing and following at
# almost every control step there.
pipeline:
  follower:
    strategy:
      hysteresis_m: 0.0
      min_dwell_s: 0.0
