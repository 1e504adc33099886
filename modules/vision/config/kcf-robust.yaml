# kcf-robust: kcf with issue 18's ingredients for small targets in front of textured ground.
# Embedded into the library at build time (modules/vision/CMakeLists.txt); `params` is a KcfParams map
# over the defaults (kcf_params.hpp), which a caller's parameters override key by key.
name: kcf-robust
description: >-
  recommended: kcf plus a stored appearance model that checks the filter's answer (a box the
  template does not recognise turns uncertain, then lost, so the ground cannot pass for the target)
  and a minimum search window for tiny targets (docs/BENCHMARKS.md, issue 18)
params:
  appearance_check: true
  min_window_px: 48
