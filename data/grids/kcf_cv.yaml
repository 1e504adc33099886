# The cross-validation grid of `kcf` (issue 18 item 1): the three parameters issue 18 names for small
# targets against textured background, each with the current default first (a tie keeps it):
#   padding         the search window, (1 + padding) x the target (TPAMI 2015 sec. 7: 1.5)
#   interp_factor   the model's learning rate per frame (TPAMI 2015 sec. 7, HOG: 0.02)
#   loss_threshold  the response peak under which the target is lost (seed 000 III-B: 0.17)
# 27 points. Used by: skytrack bench --cv --cv-grid data/grids/kcf_cv.yaml (docs/BENCHMARKS.md).
tracker: kcf
description: kcf's window, learning rate and loss threshold
params:
  padding: [1.5, 1.0, 2.5]
  interp_factor: [0.02, 0.01, 0.04]
  loss_threshold: [0.17, 0.12, 0.22]
