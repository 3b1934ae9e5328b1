#!/usr/bin/env python3
"""signbot's per-step rewards beside the authors' environment's, step by step.

    python3 benches/authors_env_trace.py --repo MIMICTEST_DIR --out trace
    signbot --config config/paper.yaml evaluate --motion ../shared/data/tuning_motion_whole.json \\
        --controller retarget --trace signbot.csv
    python3 benches/compare_authors_trace.py trace.npz signbot.csv

Prints both scores, each reward factor's mean and per-step correlation, and the mean reward by
steps since the last keyframe target jump (the authors' targets jump every 8 physics steps).
"""

import argparse
import csv

import numpy as np

# The authors' factor order (trace.npz's `factors` columns) and signbot's names for them.
FACTORS = [
    ("body_pose", "pose_body"),
    ("body_vel", "vel_body"),
    ("hands_pose", "pose_hand"),
    ("hands_vel", "vel_hand"),
    ("end_eff", "end_effector"),
    ("root", "root"),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("authors", help="trace.npz from benches/authors_env_trace.py")
    ap.add_argument("signbot", help="CSV from `signbot evaluate --trace`")
    args = ap.parse_args()
    theirs = np.load(args.authors)
    rows = list(csv.DictReader(open(args.signbot)))
    n = min(len(rows), len(theirs["reward"]))
    a = theirs["reward"][:n]
    b = np.array([float(r["total"]) for r in rows[:n]])
    print(f"steps {n}: authors {a.sum():.1f}, signbot {b.sum():.1f} "
          f"({100 * (b.sum() / a.sum() - 1):+.2f}%), per-step correlation {np.corrcoef(a, b)[0, 1]:.3f}")
    print(f"{'factor':<14}{'authors':>9}{'signbot':>9}{'corr':>7}")
    for col, (theirs_name, ours) in enumerate(FACTORS):
        f = theirs["factors"][:n, col]
        s = np.array([float(r["r_" + ours]) for r in rows[:n]])
        corr = np.corrcoef(f, s)[0, 1] if f.std() > 0 and s.std() > 0 else float("nan")
        print(f"{ours:<14}{f.mean():>9.4f}{s.mean():>9.4f}{corr:>7.3f}")
    since = theirs["steps_since_jump"][:n]
    print("mean reward by steps since the last target jump (authors / signbot):")
    for k in range(int(since.max()) + 1):
        m = since == k
        print(f"  {k}: {a[m].mean():.4f} / {b[m].mean():.4f}")


if __name__ == "__main__":
    main()
