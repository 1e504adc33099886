# issue 18 tuning: kcf-cur, and lost under 0.3 x the average similarity for 30 frames in a row
name: kcf-cl
base: kcf
params:
  appearance_check: true
  appearance_uncertain_factor: 0.8
  appearance_lost_factor: 0.3
  appearance_frames: 30
  appearance_redetect_factor: 0.7
