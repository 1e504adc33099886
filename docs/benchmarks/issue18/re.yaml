# issue 18 tuning: kcf + cur+e
name: kcf-re
base: kcf
params:
  appearance_check: true
  appearance_uncertain_factor: 0.8
  appearance_lost_factor: 0.0
  appearance_redetect_factor: 0.7
  aspect_adaptation: true
