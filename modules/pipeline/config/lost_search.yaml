# Issue 18 item 6's lost-target behaviour: hover 1.5 s, follow the prediction and climb 5 m (seed 002),
# sweep the camera over where the target can be, then hold and await the operator.
pipeline:
  lost_behaviour:
    mode: search
