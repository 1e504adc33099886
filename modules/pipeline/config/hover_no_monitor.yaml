# The pipeline as before issue 18 items 5-6: seed 000's hover while lost, no false-lock monitor.
pipeline:
  false_lock:
    enabled: false
  lost_behaviour:
    mode: hover
