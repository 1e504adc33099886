# `skytrack sim --config` parameters (closed_loop::ClosedLoopParams): seed 000's switchable strategy with the two
# guards against chattering at the band edge d_max (control/tracking_strategy.hpp). The paper states none; these
# values are the default since issue 13, and this file names them (strategy_paper.yaml is the unguarded rule).
# 1 m and 1 s were chosen by hand for the Lyapunov vs PID comparison (commit d5f4369) and measured on seeds 1-20
# (docs/BENCHMARKS.md); nothing tuned them.
pipeline:
  follower:
    strategy:
      hysteresis_m: 1.0   # leave the band by 1 m before observing turns into following
      min_dwell_s: 1.0    # stay at least 1 s in observing or following
