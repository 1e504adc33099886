#!/usr/bin/env python3
"""Leave-one-dataset-out by hand over `skytrack bench` per_sequence.csv files (issue 18, before bench's
own --cv option).

    lodo.py --choose kcf-c30,kcf-c50,kcf-c70 [--also kcf,opencv-csrt] RUN_DIR [RUN_DIR ...]

For each dataset group (the first path component of a sequence name: antiuav_ir, dtb70,
halmstad_drone, otb, uav123_10fps), the candidate with the best mean AUC over the sequences of the
OTHER four groups is chosen, and its AUC on the held-out group is reported. The cross-validated mean
is the mean over the 15 sequences of the held-out AUCs (each sequence scored by the candidate chosen
without its group). Also prints each tracker's AUC per group and its confident-wrong share.
"""
import argparse
import csv
import collections


def load(dirs):
    rows = {}
    for d in dirs:
        with open(f"{d}/per_sequence.csv") as f:
            for r in csv.DictReader(f):
                rows[(r["tracker"], r["sequence"])] = r
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--choose", required=True, help="candidates, comma-separated")
    ap.add_argument("--also", default="", help="trackers reported beside them")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    rows = load(a.runs)
    cands = a.choose.split(",")
    also = [t for t in a.also.split(",") if t]
    seqs = sorted({s for (_, s) in rows})
    group = {s: s.split("/")[0] for s in seqs}
    groups = sorted(set(group.values()))
    auc = lambda t, s: float(rows[(t, s)]["success_auc"])
    cw = lambda t, s: (int(rows[(t, s)]["confident_wrong_frames"]), int(rows[(t, s)]["gt_present_frames"]))

    print("| tracker | " + " | ".join(groups) + " | mean (15) | confident-wrong (mean share) |")
    print("| --- |" + " ---: |" * (len(groups) + 2))
    for t in cands + also:
        per = [sum(auc(t, s) for s in seqs if group[s] == g) / sum(1 for s in seqs if group[s] == g) for g in groups]
        mean = sum(auc(t, s) for s in seqs) / len(seqs)
        share = sum(cw(t, s)[0] / max(1, cw(t, s)[1]) for s in seqs) / len(seqs)
        print(f"| `{t}` | " + " | ".join(f"{v:.3f}" for v in per) + f" | {mean:.3f} | {100 * share:.1f}% |")
    print()
    print("| held-out group | chosen on the other four | its AUC there (tuning) | AUC on the held-out group |")
    print("| --- | --- | ---: | ---: |")
    held = {}
    for g in groups:
        train = [s for s in seqs if group[s] != g]
        best = max(cands, key=lambda t: sum(auc(t, s) for s in train) / len(train))
        tr = sum(auc(best, s) for s in train) / len(train)
        test = [s for s in seqs if group[s] == g]
        for s in test:
            held[s] = (best, auc(best, s), cw(best, s))
        print(f"| {g} | `{best}` | {tr:.3f} | {sum(auc(best, s) for s in test) / len(test):.3f} |")
    cv = sum(v[1] for v in held.values()) / len(held)
    cw_share = sum(v[2][0] / max(1, v[2][1]) for v in held.values()) / len(held)
    print(f"\ncross-validated mean AUC over {len(held)} sequences: {cv:.3f}; confident-wrong (mean share): {100 * cw_share:.1f}%")


if __name__ == "__main__":
    main()
