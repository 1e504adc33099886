# `skytrack sim --config` parameters (closed_loop::ClosedLoopParams): seed 000's switchable strategy with the two
# optional guards against chattering at the band edge d_max (control/tracking_strategy.hpp). The paper states
# none (both 0 by default); with the band's edge as the following law's set-point E(d) = d_max (eq. 9), the
# vehicle otherwise switches between observing and following at almost every control step there.
pipeline:
  follower:
    strategy:
      hysteresis_m: 1.0   # leave the band by 1 m before observing turns into following
      min_dwell_s: 1.0    # stay at least 1 s in observing or following
