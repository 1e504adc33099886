#!/usr/bin/env python3
"""Draws the OPE success, precision and normalised-precision plots of a `skytrack bench` run.

Usage: plot_bench.py CURVES_JSON OUTPUT_DIR

CURVES_JSON is the curves.json that `skytrack bench` writes: the overall (mean over sequences)
curves of every tracker and their thresholds. Writes success.png, precision.png and
norm_precision.png into OUTPUT_DIR, in the style of the OTB/pysot plots: one line per tracker,
legend sorted best first with the success AUC, the precision at 20 px or the normalised precision
at 0.2.

Exit codes: 0 written, 2 bad arguments or input, 3 matplotlib missing.
"""
import json
import os
import sys

def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    curves_path, out_dir = argv[1], argv[2]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plot_bench.py: matplotlib is not installed for {sys.executable} ({e}); "
              "install it with `apt-get install python3-matplotlib` (scripts/install-deps.sh)", file=sys.stderr)
        return 3
    try:
        with open(curves_path, encoding="utf-8") as f:
            data = json.load(f)
        trackers = data["trackers"]
        th = data["thresholds"]
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_bench.py: cannot read {curves_path}: {e}", file=sys.stderr)
        return 2
    title = data.get("title", "")
    os.makedirs(out_dir, exist_ok=True)

    # Distinct colours and line styles, so up to 40 trackers stay tellable apart in print.
    colours = plt.get_cmap("tab10").colors
    styles = ["-", "--", "-.", ":"]

    def draw(key, score_key, xs, xlabel, ylabel, name, score_fmt, marker_x):
        order = sorted(trackers, key=lambda t: t[score_key], reverse=True)
        fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
        for i, t in enumerate(order):
            ax.plot(xs, t[key], color=colours[i % len(colours)], linestyle=styles[(i // len(colours)) % len(styles)],
                    linewidth=2, label=f"{t['name']} [{score_fmt.format(t[score_key])}]")
        if marker_x is not None:
            ax.axvline(marker_x, color="0.6", linewidth=0.8, linestyle=":")
        ax.set_xlim(xs[0], xs[-1])
        ax.set_ylim(0, 1.0)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(f"{name} plots of OPE" + (f" on {title}" if title else ""))
        ax.grid(True, color="0.85", linewidth=0.6)
        ax.legend(loc="best", fontsize=8, framealpha=0.9)
        fig.tight_layout()
        path = os.path.join(out_dir, f"{key}.png")
        fig.savefig(path)
        plt.close(fig)
        return path

    written = [
        draw("success", "success_auc", th["success_iou"], "Overlap threshold", "Success rate", "Success", "{:.3f}", None),
        draw("precision", "precision_20px", th["precision_px"], "Location error threshold (px)", "Precision",
             "Precision", "{:.3f}", 20),
        draw("norm_precision", "norm_precision_0_2", th["norm_precision"], "Normalised location error threshold",
             "Normalised precision", "Normalised precision", "{:.3f}", 0.2),
    ]
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
