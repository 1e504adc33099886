# Ablation: the pipeline's false-lock monitor off (pipeline/false_lock_monitor.hpp).
pipeline:
  false_lock:
    enabled: false
