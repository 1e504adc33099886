# kcf-robust: kcf with issue 18's appearance check, for small targets in front of textured ground.
# Embedded into the library at build time (modules/vision/CMakeLists.txt); `params` is a KcfParams map
# over the defaults (kcf_params.hpp), which a caller's parameters override key by key.
# Chosen by leave-one-dataset-out over ../shared/datasets (docs/BENCHMARKS.md, issue 18): of the
# appearance check's three forms (status only; + a gate on re-detections; + a loss after 30 frames),
# the status-only form won on all five folds; the minimum window (min_window_px 48, 64) and the
# aspect-ratio filter (aspect_adaptation) lost on the held-out groups and stay off.
name: kcf-robust
description: >-
  recommended: kcf plus a stored appearance model that checks the filter's answer: a box no more like
  the target's template than the ground around it is reported uncertain, never tracking, so the
  background cannot pass for the target (same boxes as kcf; docs/BENCHMARKS.md, issue 18)
params:
  appearance_check: true
  # uncertain under 0.8 x the running average similarity (synthetic scene of small_target_test and
  # antiuav_ir/video_4's first 40 frames looked at; the 0.8 was not swept)
  appearance_uncertain_factor: 0.8
  # no loss and no gate on re-detections by appearance: both cost AUC on held-out groups
  appearance_lost_factor: 0.0
  appearance_redetect_factor: 0.0
