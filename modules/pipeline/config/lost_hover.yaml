# Seed 000's lost-target behaviour (III-B): the vehicle hovers while the tracker re-detects, for as long
# as it takes. `skytrack sim --config modules/pipeline/config/lost_hover.yaml`.
pipeline:
  lost_behaviour:
    mode: hover
