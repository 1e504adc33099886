# Seed 000's lost-target behaviour (III-B): the vehicle hovers while the tracker re-detects, for as long
# as it takes. The default (docs/BENCHMARKS.md, issue 18); this file names it. `skytrack sim --config modules/pipeline/config/lost_hover.yaml`.
pipeline:
  lost_behaviour:
    mode: hover
