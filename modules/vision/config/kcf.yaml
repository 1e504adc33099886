# kcf: skytrack's KCF with the defaults of KcfParams (modules/vision/include/skytrack/vision/kcf_params.hpp).
# Embedded into the library at build time (modules/vision/CMakeLists.txt); `params` is a KcfParams map
# over the defaults, which a caller's parameters override key by key.
name: kcf
description: >-
  skytrack KCF (Henriques TPAMI 2015): fHOG + colour, Gaussian kernel, sub-cell peak, DSST scale, seed-000
  loss detection with a colour-evidence occlusion check, and frame-difference re-detection with
  camera-motion compensation
params: {}
