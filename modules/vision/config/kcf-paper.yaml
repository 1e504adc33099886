# kcf-paper: the ablation baseline, the paper's KCF (Henriques et al. TPAMI 2015: fHOG only, cosine
# window, no scale, search at the last position only) with seed 000's loss detection and re-detection
# by plain frame differencing (no camera-motion compensation).
# Embedded into the library at build time (modules/vision/CMakeLists.txt); `params` is a KcfParams map
# over the defaults (kcf_params.hpp), which a caller's parameters override key by key.
name: kcf-paper
description: >-
  ablation of kcf: the paper's KCF (fHOG, cosine window, no scale) with seed 000's loss detection and
  plain frame-difference re-detection
params:
  colour_features: false
  window_sigma_factor: 0.0
  velocity_prediction: false
  local_search: false
  scale_adaptation: false
  redetect_scale_levels: 0
  train_on_detection_sample: false
  motion:
    compensate_motion: false
