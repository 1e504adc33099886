#!/usr/bin/env python3
"""Draws the OPE success, precision and normalised-precision plots of a `skytrack bench` run.

Usage: plot_bench.py CURVES_JSON OUTPUT_DIR

CURVES_JSON is the curves.json that `skytrack bench` writes: the overall (mean over sequences)
curves of every tracker and their thresholds. Writes success.png, precision.png and
norm_precision.png into OUTPUT_DIR, in the style of the OTB/pysot plots: one line per tracker,
legend sorted best first with the success AUC, the precision at 20 px or the normalised precision
at 0.2. Also two bar charts, one bar per tracker, drawn when some tracker has a value:
confident_wrong.png (share of target-present frames where the tracker said `tracking` with IoU < 0.1)
and recovery.png (median time to recover after a failure, seconds, labelled with the failures and
how many never recovered). A tracker without a value (no per-frame status, no recovered failure)
is labelled "n/a" (or "no failure").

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

    def bars(value_key, ylabel, name, file_name, label_of, missing_label=lambda t: "n/a"):
        have = [t for t in trackers if t.get(value_key) is not None]
        if not have:
            return None
        names = [t["name"] for t in trackers]
        values = [t.get(value_key) for t in trackers]
        fig, ax = plt.subplots(figsize=(max(6.4, 0.8 * len(names) + 2), 4.8), dpi=120)
        xs = list(range(len(names)))
        ax.bar(xs, [v if v is not None else 0.0 for v in values],
               color=[colours[i % len(colours)] for i in xs])
        top = max(v for v in values if v is not None)
        for x, t, v in zip(xs, trackers, values):
            ax.annotate(label_of(t) if v is not None else missing_label(t), (x, v if v is not None else 0.0),
                        xytext=(0, 3), textcoords="offset points", ha="center", va="bottom", fontsize=8)
        ax.set_xticks(xs)
        ax.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
        ax.set_ylim(0, top * 1.2 if top > 0 else 1.0)
        ax.set_ylabel(ylabel)
        ax.set_title(name + (f" on {title}" if title else ""))
        ax.grid(True, axis="y", color="0.85", linewidth=0.6)
        fig.tight_layout()
        path = os.path.join(out_dir, file_name)
        fig.savefig(path)
        plt.close(fig)
        return path

    def recovery_label(t):
        never = t.get("unrecovered_failures", 0)
        return f"{t['median_recovery_s']:.2f} s, {t.get('failures', 0)} fail." + (f", {never} never" if never else "")

    written = [
        draw("success", "success_auc", th["success_iou"], "Overlap threshold", "Success rate", "Success", "{:.3f}", None),
        draw("precision", "precision_20px", th["precision_px"], "Location error threshold (px)", "Precision",
             "Precision", "{:.3f}", 20),
        draw("norm_precision", "norm_precision_0_2", th["norm_precision"], "Normalised location error threshold",
             "Normalised precision", "Normalised precision", "{:.3f}", 0.2),
    ]
    written += [p for p in (
        bars("confident_wrong_fraction", "Share of target-present frames",
             "Confident-wrong frames (status tracking, IoU < 0.1)", "confident_wrong.png",
             lambda t: f"{100 * t['confident_wrong_fraction']:.1f}%"),
        bars("median_recovery_s", "Median time to recover (s)", "Time to recover after a failure",
             "recovery.png", recovery_label,
             lambda t: "no failure" if not t.get("failures") else f"{t['failures']} fail., none recovered"),
    ) if p is not None]
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
