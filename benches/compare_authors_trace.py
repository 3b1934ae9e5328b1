#!/usr/bin/env python3
"""signbot's per-step rewards beside the authors' environment's, step by step.

    python3 benches/authors_env_trace.py --repo MIMICTEST_DIR --out trace
    signbot --config config/paper.yaml evaluate --motion ../shared/data/tuning_motion_whole.json \\
        --controller retarget --trace signbot.csv
    python3 benches/compare_authors_trace.py trace.npz signbot.csv

Prints both scores, each reward factor's mean and per-step correlation, the authors' score
recomputed with their interpolator's hand velocities, and the mean reward by steps since the
last keyframe target jump (the authors' targets jump every 8 physics steps).
"""

import argparse
import csv
import json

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
    # Their score had the reward read the interpolator's hand velocities instead of the
    # sleeping reference model's zeros (k_vh = 1e-4; every other factor as it was).
    vh = np.exp(-1e-4 * ((theirs["hand_qd_sim"] - theirs["hand_qd_ref_interp"]) ** 2).sum(1))
    awake = (theirs["reward"] / theirs["factors"][:, 3] * vh)[:n]
    print(f"authors with the interpolator's hand velocities: {awake.sum():.1f} "
          f"(hand velocity factor {vh[:n].mean():.4f})")
    # Their free root against the reference (world Y up), from the second step on (at step 0
    # the reference base is not placed yet).
    offset = (theirs["root_pos_sim"] - theirs["root_pos_ref"])[1:n]
    print("authors' root offset, sim - reference (m, x y z, Y up): mean "
          + " ".join(f"{v:+.5f}" for v in offset.mean(0))
          + ", max |.| " + " ".join(f"{v:.5f}" for v in np.abs(offset).max(0)))
    meta = json.loads(str(theirs["meta"]))
    ee = ((theirs["ee_pos_sim"] - theirs["ee_pos_ref"]) ** 2).sum(2)[:n].mean(0)
    print("authors' end effectors, mean squared position error (m^2): "
          + ", ".join(f"{name} {v:.3e}" for name, v in zip(meta["ee_link_names"], ee)))
    since = theirs["steps_since_jump"][:n]
    print("mean reward by steps since the last target jump (authors / signbot):")
    for k in range(int(since.max()) + 1):
        m = since == k
        print(f"  {k}: {a[m].mean():.4f} / {b[m].mean():.4f}")


if __name__ == "__main__":
    main()
