# issue 18 tuning: kcf + the minimum window (b), 64 px
name: kcf-b64
base: kcf
params:
  min_window_px: 64
