# `skytrack sim --config` parameters (closed_loop::ClosedLoopParams): seed 000's switchable strategy with the two
# guards against chattering at the band edge d_max (control/tracking_strategy.hpp). The paper states none, and
# the default has none (strategy_paper.yaml names that explicitly): on the development seeds 21-40 these guards,
# with the set-point shaper, lost the target in 7 runs of 20 against 3 with the shaper alone (docs/BENCHMARKS.md).
# 1 m and 1 s were chosen by hand for the Lyapunov vs PID comparison (commit d5f4369); nothing tuned them.
pipeline:
  follower:
    strategy:
      hysteresis_m: 1.0   # leave the band by 1 m before observing turns into following
      min_dwell_s: 1.0    # stay at least 1 s in observing or following
