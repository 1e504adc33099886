#!/usr/bin/env python3
"""Smoothness of the velocity set-points a closed-loop run sent, next to how well it followed (issue 13).

    scripts/command_smoothness.py LABEL=SIM_OUTPUT_DIR [LABEL=DIR ...] [--markdown]

Each DIR is a `skytrack sim --runs N` output (seed_*/control.csv and seed_*/summary.json). The set-point
metrics are computed from control.csv the way closed_loop/metrics.hpp defines them, so runs written before
those keys existed (no sent_vn/sent_ve columns: the follower's heading-frame command went to the vehicle
unchanged) are measured the same way as new ones:
  u_k    the sent horizontal velocity in world NED (sent_vn, sent_ve; else cmd_vx, cmd_vy turned by the true
         yaw uav_yaw_deg), over the active control steps (after the selection)
  total variation per second   sum |u_k - u_(k-1)| / (t_last - t_first), m/s^2
  peak acceleration            max |u_k - u_(k-1)| / dt, m/s^2
  peak jerk                    max |a_k - a_(k-1)| / dt, m/s^3
Per label: mean (median for the per-run maxima too) over the runs, following RMSE, target in view, occlusions
re-acquired, failed runs (target in view < 98 % of the time, as docs/BENCHMARKS.md counts them). Python 3 standard library only.
"""
import csv
import glob
import json
import math
import os
import statistics
import sys


def setpoint_metrics(control_csv):
    with open(control_csv, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["active"] == "1"]
    us, ts = [], []
    for r in rows:
        if "sent_vn" in r and r["sent_vn"] != "":
            u = (float(r["sent_vn"]), float(r["sent_ve"]))
        else:
            y = math.radians(float(r["uav_yaw_deg"]))
            vx, vy = float(r["cmd_vx"]), float(r["cmd_vy"])
            u = (math.cos(y) * vx - math.sin(y) * vy, math.sin(y) * vx + math.cos(y) * vy)
        us.append(u)
        ts.append(float(r["t_s"]))
    tv, peak_a, peak_j, a_prev = 0.0, 0.0, 0.0, None
    for k in range(1, len(us)):
        dt = ts[k] - ts[k - 1]
        if dt <= 0:
            continue
        d = (us[k][0] - us[k - 1][0], us[k][1] - us[k - 1][1])
        tv += math.hypot(*d)
        a = (d[0] / dt, d[1] / dt)
        peak_a = max(peak_a, math.hypot(*a))
        if a_prev is not None:
            peak_j = max(peak_j, math.hypot(a[0] - a_prev[0], a[1] - a_prev[1]) / dt)
        a_prev = a
    span = ts[-1] - ts[0] if len(ts) > 1 else 0.0
    return {"tv_per_s": tv / span if span > 0 else 0.0, "peak_accel": peak_a, "peak_jerk": peak_j}


def summarise(label, out_dir):
    runs = []
    for d in sorted(glob.glob(os.path.join(out_dir, "seed_*")), key=lambda p: int(p.rsplit("_", 1)[1])):
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        m = setpoint_metrics(os.path.join(d, "control.csv"))
        if "command_peak_jerk_m_s3" in s:  # the run's own figures must agree with ours
            assert abs(s["command_peak_jerk_m_s3"] - m["peak_jerk"]) < 1e-3 * max(1.0, m["peak_jerk"]), d
            assert abs(s["command_total_variation_m_s2"] - m["tv_per_s"]) < 1e-3 * max(1.0, m["tv_per_s"]), d
        m.update(seed=s["seed"], rmse=s["following_distance_rmse_m"], in_view=s["target_in_view_fraction"],
                 occ=s["occlusions"], reacq=s["reacquired_occlusions"], tv_old=s["command_total_variation"])
        m["failed"] = m["in_view"] < 0.98
        runs.append(m)
    if not runs:
        sys.exit(f"{out_dir}: no seed_* runs")
    mean = lambda k: statistics.mean(r[k] for r in runs)
    med = lambda k: statistics.median(r[k] for r in runs)
    return {
        "label": label, "seeds": f"{runs[0]['seed']}-{runs[-1]['seed']} ({len(runs)})",
        "tv_per_s": mean("tv_per_s"), "peak_accel_mean": mean("peak_accel"), "peak_accel_max": max(r["peak_accel"] for r in runs),
        "peak_jerk_median": med("peak_jerk"), "peak_jerk_max": max(r["peak_jerk"] for r in runs),
        "rmse_mean": mean("rmse"), "rmse_median": med("rmse"), "in_view_mean": mean("in_view"),
        "in_view_min": min(r["in_view"] for r in runs), "occ": sum(r["occ"] for r in runs), "reacq": sum(r["reacq"] for r in runs),
        "failed": [r["seed"] for r in runs if r["failed"]], "tv_follower": mean("tv_old"), "runs": runs,
    }


def main(argv):
    pairs = [a for a in argv if "=" in a]
    if not pairs:
        sys.exit(__doc__)
    rows = [summarise(*p.split("=", 1)) for p in pairs]
    print("| run | seeds | sent set-points: total variation per s (m/s^2), mean | peak acceleration (m/s^2), mean / max "
          "| peak jerk (m/s^3), median / max | following RMSE (m), mean / median | target in view, mean (min) "
          "| occlusions re-acquired | failed runs (in view < 98 %) | follower's command total variation (m/s), mean |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: |")
    for r in rows:
        failed = f"{len(r['failed'])}" + (f" {r['failed']}" if r["failed"] else "")
        print(f"| {r['label']} | {r['seeds']} | {r['tv_per_s']:.3f} | {r['peak_accel_mean']:.1f} / {r['peak_accel_max']:.1f} "
              f"| {r['peak_jerk_median']:.0f} / {r['peak_jerk_max']:.0f} | {r['rmse_mean']:.2f} / {r['rmse_median']:.2f} "
              f"| {r['in_view_mean']:.3f} ({r['in_view_min']:.3f}) | {r['reacq']} / {r['occ']} | {failed} | {r['tv_follower']:.1f} |")


if __name__ == "__main__":
    main(sys.argv[1:])
