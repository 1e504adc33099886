# issue 18 tuning: kcf + the minimum window (b), 48 px
name: kcf-b48
base: kcf
params:
  min_window_px: 48
