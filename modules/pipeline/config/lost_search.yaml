# Issue 18 item 6's lost-target behaviour (not the default; docs/BENCHMARKS.md): hover 1.5 s, follow the prediction while it is
# recent (10 s), then climb 5 m (seed 002) and sweep the camera over where the target can be, then hold and
# await the operator.
pipeline:
  lost_behaviour:
    mode: search
    predict_s: 10
