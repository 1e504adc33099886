#!/usr/bin/env python3
"""Plots of `skytrack sim` runs in the style of seed 000's figures.

Usage:
  sim_plots.py run RUN_DIR
      RUN_DIR holds control.csv, frames.csv and summary.json of one run. Writes into RUN_DIR:
        top_view.png           vehicle and target paths seen from above (seed 000 Fig. 10(a))
        velocity_commands.png  velocity and yaw-rate commands in the body frame (Fig. 9(b), 10(b))
        image_error.png        the target's offset from the image centre, u and v (what the gimbal regulates)
        distance.png           true and estimated distance with the eq. 7 band, and the excursion from it
  sim_plots.py compare OUT_PNG LABEL=RUN_DIR [LABEL=RUN_DIR ...]
      Fig. 9: the same seed under different following laws: top views and velocity commands side by side.
  sim_plots.py follow RUN_DIR
      A `skytrack follow` flight (pipeline_control.csv, pipeline_frames.csv): writes RUN_DIR/follow.png with
      the velocity and yaw-rate set-points sent, the estimated distance with the tracker's state, and each
      frame's latency from its arrival to its set-point on the wire.
  sim_plots.py error-map CSV OUT_PNG
      Fig. 8: pseudocolour map of the relative distance-estimation error over gimbal pitch and yaw, from the
      distance_error_map.csv that `skytrack sim --distance-error-map` writes.

Exit codes: 0 written, 2 bad arguments or input, 3 matplotlib missing.
"""
import csv
import json
import math
import os
import sys


def load_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    return rows


def col(rows, key, cast=float):
    return [cast(r[key]) for r in rows]


def shade(ax, t, flags, colour, label):
    """Shades the time spans where flags is true."""
    start = None
    first = True
    for i, f in enumerate(flags):
        if f and start is None:
            start = t[i]
        if (not f or i == len(flags) - 1) and start is not None:
            end = t[i]
            ax.axvspan(start, end, color=colour, alpha=0.25, lw=0, label=label if first else None)
            first = False
            start = None


def plot_run(plt, run_dir):
    control = [r for r in load_csv(os.path.join(run_dir, "control.csv")) if r["active"] == "1"]
    frames = [r for r in load_csv(os.path.join(run_dir, "frames.csv")) if r["processed"] == "1"]
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    title = f"{summary.get('scenario', '')}, seed {summary.get('seed', '')}, {summary.get('controller', '')}"
    t = col(control, "t_s")

    # Fig. 10(a): trajectories, east to the right, north up.
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.plot(col(control, "target_e"), col(control, "target_n"), color="tab:blue", lw=1.5, label="target (truth)")
    est = [r for r in control if r["est_valid"] == "1"]
    ax.plot(col(est, "est_e"), col(est, "est_n"), color="tab:cyan", lw=0.8, ls=":", label="target (IMM-EKF)")
    ax.plot(col(control, "uav_e"), col(control, "uav_n"), color="tab:red", lw=1.5, label="UAV (truth)")
    ax.plot(float(control[0]["uav_e"]), float(control[0]["uav_n"]), "o", color="tab:red")
    ax.plot(float(control[0]["target_e"]), float(control[0]["target_n"]), "o", color="tab:blue")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("Trajectories: " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "top_view.png"), dpi=120)
    plt.close(fig)

    # Fig. 9(b) / 10(b): body-frame velocity commands and yaw rate.
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    lost = [r["phase"] == "lost" for r in control]
    observing = [r["mode"] == "observing" for r in control]
    # What went to the vehicle after the set-point shaper (issue 13; world NED in control.csv), in the same
    # heading frame as the follower's command (turned back with the true yaw).
    sent = {}
    if control and "sent_vn" in control[0]:
        yaw = [math.radians(float(r["uav_yaw_deg"])) for r in control]
        vn, ve = col(control, "sent_vn"), col(control, "sent_ve")
        sent["cmd_vx"] = [math.cos(y) * n + math.sin(y) * e for y, n, e in zip(yaw, vn, ve)]
        sent["cmd_vy"] = [-math.sin(y) * n + math.cos(y) * e for y, n, e in zip(yaw, vn, ve)]
        sent["cmd_yaw_rate_deg_s"] = col(control, "sent_yaw_rate_deg_s")
    for ax, key, label in ((axes[0], "cmd_vx", "v_x command (m/s)"), (axes[1], "cmd_vy", "v_y command (m/s)"),
                           (axes[2], "cmd_yaw_rate_deg_s", "yaw-rate command (deg/s)")):
        ax.plot(t, col(control, key), color="k", lw=0.9, label="follower")
        if key in sent:
            ax.plot(t, sent[key], color="tab:orange", lw=0.9, label="sent (shaped)")
        shade(ax, t, observing, "tab:green", "observing")
        shade(ax, t, lost, "tab:red", "lost (hover)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[2].set_xlabel("time (s)")
    axes[0].set_title("Commands: " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "velocity_commands.png"), dpi=120)
    plt.close(fig)

    # Image-plane error: the centre of the target's true box (the point the gimbal centres) minus the
    # principal point.
    cx, cy = summary["camera"]["cx_px"], summary["camera"]["cy_px"]
    ft = col(frames, "t_capture_s")
    visible = [r["truth_in_view"] == "1" and float(r["truth_w"]) > 0 for r in frames]
    eu = [float(r["truth_x"]) + float(r["truth_w"]) / 2 - cx if v else math.nan for r, v in zip(frames, visible)]
    ev = [float(r["truth_y"]) + float(r["truth_h"]) / 2 - cy if v else math.nan for r, v in zip(frames, visible)]
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(ft, eu, lw=0.8, label="u - u0")
    ax.plot(ft, ev, lw=0.8, label="v - v0")
    shade(ax, ft, [r["phase"] == "lost" for r in frames], "tab:red", "lost")
    w, h = summary["camera"]["width_px"], summary["camera"]["height_px"]
    for y in (-w / 2, w / 2):
        ax.axhline(y, color="tab:blue", lw=0.5, ls="--")
    for y in (-h / 2, h / 2):
        ax.axhline(y, color="tab:orange", lw=0.5, ls="--")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("target offset from image centre (px)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("Image-plane error: " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "image_error.png"), dpi=120)
    plt.close(fig)

    # Distance: true, estimated, the band, and the excursion from it (eq. 8-9 on the truth).
    d = col(control, "true_d_m")
    dmin, dmax = col(control, "d_min_m"), col(control, "d_max_m")
    exc = [x - lo if x < lo else (x - hi if x > hi else 0.0) for x, lo, hi in zip(d, dmin, dmax)]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    axes[0].plot(t, d, color="tab:blue", lw=1.0, label="true distance")
    de = [float(r["est_d_m"]) if r["est_valid"] == "1" else math.nan for r in control]
    axes[0].plot(t, de, color="tab:cyan", lw=0.8, ls=":", label="estimated distance")
    axes[0].plot(t, dmin, color="k", lw=0.6, ls="--", label="d_min, d_max (eq. 7)")
    axes[0].plot(t, dmax, color="k", lw=0.6, ls="--")
    shade(axes[0], t, lost, "tab:red", "lost")
    axes[0].set_ylabel("distance (m)")
    axes[0].grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].plot(t, exc, color="tab:purple", lw=0.9)
    axes[1].set_ylabel("outside band (m)")
    axes[1].set_xlabel("time (s)")
    axes[1].grid(True, alpha=0.3)
    axes[0].set_title("Distance: " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "distance.png"), dpi=120)
    plt.close(fig)


def plot_compare(plt, out_png, pairs):
    runs = []
    for p in pairs:
        if "=" not in p:
            raise ValueError(f"expected LABEL=RUN_DIR, got {p!r}")
        label, run_dir = p.split("=", 1)
        control = [r for r in load_csv(os.path.join(run_dir, "control.csv")) if r["active"] == "1"]
        runs.append((label, control))
    colours = ["tab:red", "tab:green", "tab:purple", "tab:orange"]
    fig = plt.figure(figsize=(13, 6))
    ax0 = fig.add_subplot(1, 2, 1)
    ax0.plot(col(runs[0][1], "target_e"), col(runs[0][1], "target_n"), color="tab:blue", lw=1.5, label="target")
    for (label, c), colour in zip(runs, colours):
        ax0.plot(col(c, "uav_e"), col(c, "uav_n"), color=colour, lw=1.0, label=f"UAV, {label}")
    ax0.set_xlabel("east (m)")
    ax0.set_ylabel("north (m)")
    ax0.set_aspect("equal", adjustable="datalim")
    ax0.grid(True, alpha=0.3)
    ax0.legend(loc="best", fontsize=8)
    ax0.set_title("(a) trajectories")
    for i, key in enumerate(("cmd_vx", "cmd_vy")):
        ax = fig.add_subplot(2, 2, 2 + 2 * i)
        for (label, c), colour in zip(runs, colours):
            ax.plot(col(c, "t_s"), col(c, key), color=colour, lw=0.8, label=label)
        ax.set_ylabel(key.replace("cmd_", "") + " command (m/s)")
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.set_title("(b) velocity commands")
            ax.legend(loc="upper right", fontsize=8)
        else:
            ax.set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)


def plot_follow(plt, run_dir):
    control = load_csv(os.path.join(run_dir, "pipeline_control.csv"))
    frames = [r for r in load_csv(os.path.join(run_dir, "pipeline_frames.csv")) if r["status"] != ""]
    t0 = float(control[0]["t_s"])
    t = [float(r["t_s"]) - t0 for r in control]
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    ax[0].plot(t, col(control, "cmd_vx_m_s"), label="vx (sent)")
    ax[0].plot(t, col(control, "cmd_vy_m_s"), label="vy (sent)")
    ax[0].set_ylabel("m/s")
    a2 = ax[0].twinx()
    a2.plot(t, col(control, "cmd_yaw_rate_deg_s"), color="tab:green", alpha=0.6, label="yaw rate")
    a2.set_ylabel("deg/s")
    ax[0].legend(loc="upper left")
    ax[0].set_title("set-points sent to the vehicle")
    ax[1].plot(t, col(control, "distance_m"), label="estimated distance")
    shade(ax[1], t, [r["phase"] == "lost" for r in control], "tab:red", "target lost")
    shade(ax[1], t, [r["mode"] == "following" for r in control], "tab:blue", "following")
    ax[1].set_ylabel("m")
    ax[1].legend(loc="upper left")
    camera_latency_s = 0.0
    try:
        with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
            camera_latency_s = float(json.load(f).get("camera_latency_s", 0.0))
    except (OSError, ValueError):
        pass
    if frames:
        tf = [float(r["t_now_s"]) - t0 for r in frames]
        lat = [float(r["t_now_s"]) - float(r["t_capture_s"]) - camera_latency_s for r in frames]
        ax[2].plot(tf, [1e3 * v for v in lat], ".", markersize=2, label="arrival to set-point on the wire")
        ax[2].set_ylabel("ms")
        ax[2].legend(loc="upper left")
    ax[2].set_xlabel("s since the first control step")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "follow.png"), dpi=110)
    plt.close(fig)


def plot_error_map(plt, csv_path, out_png):
    rows = load_csv(csv_path)
    pitches = sorted({float(r["pitch_deg"]) for r in rows})
    yaws = sorted({float(r["yaw_deg"]) for r in rows})
    grid = [[math.nan] * len(yaws) for _ in pitches]
    for r in rows:
        grid[pitches.index(float(r["pitch_deg"]))][yaws.index(float(r["yaw_deg"]))] = 100.0 * float(r["mean_abs_relative"])
    fig, ax = plt.subplots(figsize=(8, 5))
    step_y = (yaws[1] - yaws[0]) if len(yaws) > 1 else 1.0
    step_p = (pitches[1] - pitches[0]) if len(pitches) > 1 else 1.0
    extent = [yaws[0] - step_y / 2, yaws[-1] + step_y / 2, pitches[0] - step_p / 2, pitches[-1] + step_p / 2]
    im = ax.imshow(grid, origin="lower", aspect="auto", extent=extent, cmap="jet")
    fig.colorbar(im, ax=ax, label="mean |relative distance error| (%)")
    ax.set_xlabel("gimbal yaw (deg)")
    ax.set_ylabel("gimbal pitch from the vertical (deg)")
    ax.set_title("Distance-estimation error over gimbal angles (seed 000 Fig. 8)")
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"sim_plots.py: matplotlib is not installed for {sys.executable} ({e}); "
              "install it with `apt-get install python3-matplotlib` (scripts/install-deps.sh)", file=sys.stderr)
        return 3
    try:
        if argv[1] == "run" and len(argv) == 3:
            plot_run(plt, argv[2])
        elif argv[1] == "follow" and len(argv) == 3:
            plot_follow(plt, argv[2])
        elif argv[1] == "compare" and len(argv) >= 4:
            plot_compare(plt, argv[2], argv[3:])
        elif argv[1] == "error-map" and len(argv) == 4:
            plot_error_map(plt, argv[2], argv[3])
        else:
            print(__doc__.strip(), file=sys.stderr)
            return 2
    except (OSError, ValueError, KeyError, IndexError) as e:
        print(f"sim_plots.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
