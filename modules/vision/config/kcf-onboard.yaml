# kcf-onboard: kcf as the onboard closed loop runs it (`skytrack sim`'s default tracker).
# Embedded into the library at build time (modules/vision/CMakeLists.txt); `params` is a KcfParams map
# over the defaults (kcf_params.hpp), which a caller's parameters override key by key.
name: kcf-onboard
description: >-
  kcf for the onboard closed loop (skytrack sim's default): also re-centres the box on the target's
  colours and keeps the occlusion check's reference peak through a re-detection, which stop the
  drift after partial occlusions, confirms a re-detection over 3 frames and searches twice as far,
  and runs its scale filter and motion detector at 15 Hz; below kcf on the real sequences
  (docs/BENCHMARKS.md)
# Provenance: every value below was chosen on the default closed-loop scenario's tuning seeds 1-20
# (issue 3: 0ec3eef, cedf1d7, 2055cda; the motion detector's and the intervals in issue 3's speed work)
# and checked on shared-15 (docs/TUNING.md).
params:
  # Partial occlusions by trees leave the filter half on the occluder: the colours say where the target is.
  colour_recentre_weight: 0.15
  keep_reference_peak: true
  # A chance match on clutter while the target is hidden rarely passes 3 frames in a row at one place.
  redetect_confirm_frames: 3
  # Rings two target sizes apart: the window spans 2.5 (1 + padding), so they still cover the plane,
  # and the same windows reach twice as far. A small target that walked on while the estimate went
  # stale (seed 10 of the default scenario: 8 x 22 px, 150-230 px from its last place) is found.
  search_step_factor: 2.0
  # The scale filter and, while lost, the moving-object detector at least every 1/15 s: every second
  # frame of the 30 Hz closed loop (the larger part of the cost), every frame at 10 fps.
  scale_interval_s: 0.0666667
  redetect_motion_interval_s: 0.0666667
  motion:
    # The global motion from 200 corners in 15 px windows (not 400 in 21): a hovering camera's
    # frame-to-frame motion is a few pixels, and Lucas-Kanade was 9.6 of the detector's 17 ms.
    max_features: 200
    lk_window_px: 15
