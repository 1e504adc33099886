# kcf-no-evidence: ablation of kcf without the colour-evidence occlusion check.
# Embedded into the library at build time (modules/vision/CMakeLists.txt); `params` is a KcfParams map
# over the defaults (kcf_params.hpp), which a caller's parameters override key by key.
name: kcf-no-evidence
description: >-
  ablation of kcf: without the colour-evidence occlusion check (loss from the response alone, as seed 000)
params:
  occlusion_evidence_factor: 0.0
