# issue 18 tuning: kcf + the appearance check (c) as a status only: uncertain under 0.8 x the
# average similarity; never lost by it, no gate on re-detections
name: kcf-cu
base: kcf
params:
  appearance_check: true
  appearance_uncertain_factor: 0.8
  appearance_lost_factor: 0.0
  appearance_redetect_factor: 0.0
