# issue 18 tuning: kcf-cu, and re-detection candidates need 0.7 x the average similarity
name: kcf-cur
base: kcf
params:
  appearance_check: true
  appearance_uncertain_factor: 0.8
  appearance_lost_factor: 0.0
  appearance_redetect_factor: 0.7
