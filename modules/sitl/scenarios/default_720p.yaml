# (Not a suite scenario: modules/sim/scenarios holds those.) The default scenario with a 1280x720 camera (same 60 deg field of view): for the latency figure of
# issue 13 at 720p (`skytrack sim --mavlink` + `skytrack follow`). Everything not given is the default's.
name: default_720p
camera:
  width_px: 1280
  height_px: 720
