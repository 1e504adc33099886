# issue 18 tuning: kcf + the aspect-ratio filter (e)
name: kcf-e
base: kcf
params:
  aspect_adaptation: true
