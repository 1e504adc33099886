#!/usr/bin/env python3
"""Draws the cross-validation plot of a `skytrack bench --cv` run.

Usage: plot_cv.py CV_PLOT_JSON OUTPUT_PNG

CV_PLOT_JSON is the cv_plot.json that `skytrack bench --cv` writes. One panel per tracker, one pair
of bars per fold (the held-out group): the chosen point's mean AUC on the training groups (tuned)
and on the held-out group. A dashed line marks the cross-validated AUC, a dotted one the AUC tuned
on everything (in-sample). Untuned trackers (defaults) have one score per fold: their bars are equal
unless the groups differ.

Exit codes: 0 written, 2 bad arguments or input, 3 matplotlib missing.
"""
import json
import math
import sys


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    src, out = argv[1], argv[2]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plot_cv.py: matplotlib is not installed for {sys.executable} ({e}); "
              "install it with `apt-get install python3-matplotlib` (scripts/install-deps.sh)", file=sys.stderr)
        return 3
    try:
        with open(src, encoding="utf-8") as f:
            data = json.load(f)
        folds = data["folds"]
        trackers = data["trackers"]
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_cv.py: cannot read {src}: {e}", file=sys.stderr)
        return 2
    if not trackers or not folds:
        print(f"plot_cv.py: {src} has no tracker or no fold", file=sys.stderr)
        return 2
    n = len(trackers)
    cols = min(n, 2)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.4 * cols, 3.6 * rows), dpi=110, squeeze=False)
    x = list(range(len(folds)))
    w = 0.38
    for i, t in enumerate(trackers):
        ax = axes[i // cols][i % cols]
        tr = [v if v is not None else float("nan") for v in t["training_auc"]]
        ho = [v if v is not None else float("nan") for v in t["held_out_auc"]]
        ax.bar([k - w / 2 for k in x], tr, w, label="training (tuned)", color="#9ecae1")
        ax.bar([k + w / 2 for k in x], ho, w, label="held-out", color="#3182bd")
        if t.get("cv_auc") is not None:
            ax.axhline(t["cv_auc"], color="#de2d26", linestyle="--", linewidth=1.2,
                       label=f"cross-validated {t['cv_auc']:.3f}")
        ax.axhline(t["all_auc"], color="0.3", linestyle=":", linewidth=1.2,
                   label=f"tuned on everything {t['all_auc']:.3f}")
        ax.set_xticks(x)
        ax.set_xticklabels(folds, rotation=20, ha="right", fontsize=8)
        ax.set_ylim(0, 1)
        ax.set_ylabel("success AUC")
        ax.set_title(t["name"], fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    for j in range(n, rows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle(data.get("title", ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
