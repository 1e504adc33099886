# kcf-robust: kcf with issue 18's ingredients for small targets in front of textured ground.
# Embedded into the library at build time (modules/vision/CMakeLists.txt); `params` is a KcfParams map
# over the defaults (kcf_params.hpp), which a caller's parameters override key by key.
name: kcf-robust
description: >-
  recommended: kcf plus a stored appearance model that checks the filter's answer (a box no more
  like the target's template than its surroundings are turns uncertain, then lost, so the ground
  cannot pass for the target) (docs/BENCHMARKS.md, issue 18)
params:
  appearance_check: true
  appearance_uncertain_factor: 0.8
  appearance_lost_factor: 0.3
  appearance_frames: 30
  appearance_redetect_factor: 0.7
