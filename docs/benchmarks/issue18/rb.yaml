# issue 18 tuning: kcf + cur+b48
name: kcf-rb
base: kcf
params:
  appearance_check: true
  appearance_uncertain_factor: 0.8
  appearance_lost_factor: 0.0
  appearance_redetect_factor: 0.7
  min_window_px: 48
