#!/usr/bin/env python3
"""PyBullet side of the physics benchmark: the same URDF, the same PD gains, the same clip.

    pip install pybullet
    pip install pybullet pyyaml
    python3 benches/pybullet_compare.py CLIP.json [--steps 5000] [--body urdf/signbot.body.yaml]

CLIP.json is a signbot clip (for example from `signbot import deepmimic`). The body is loaded
with its root pinned to the world and the URDF's own inertias, gravity on, 240 Hz, one step per call, and every
joint tracks the clip with PyBullet's stable PD (STABLE_PD_CONTROL) using the kp, kd and torque
limit of its class from the body description, target velocity = the clip's velocity, as `signbot bench`
does. It prints one JSON object like `signbot bench --json`, plus the mean tracking error.
"""

import argparse
import json
import math
import os
import sys
import time

import pybullet as p

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from peer_common import load_gains, sampler  # noqa: E402
ROOT = os.path.dirname(HERE)

FRAMES = set()


def frame_links(urdf):
    """Links of the URDF that have no <inertial> (pure frames)."""
    import xml.etree.ElementTree as ET
    return {l.get("name") for l in ET.parse(urdf).getroot().iter("link") if l.find("inertial") is None}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("clip")
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--body", default=os.path.join(ROOT, "urdf/signbot.body.yaml"))
    ap.add_argument("--urdf", default=os.path.join(ROOT, "urdf/signbot.urdf"))
    args = ap.parse_args()

    clip = json.load(open(args.clip))
    names = clip["joints"]

    FRAMES.update(frame_links(args.urdf))
    p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81)
    p.setTimeStep(1.0 / 240.0)
    # PyBullet's C++ stable PD assumes a floating base (bullet3 issue #2716): load the body
    # floating, give the massless `world` link 1 kg so it is not static, and pin it with a
    # fixed constraint.
    body = p.loadURDF(args.urdf, useFixedBase=False, flags=p.URDF_USE_INERTIA_FROM_FILE)
    p.changeDynamics(body, -1, mass=1.0, localInertiaDiagonal=[0.01] * 3)
    p.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [0, 0, 0])
    index = {}
    for j in range(p.getNumJoints(body)):
        info = p.getJointInfo(body, j)
        if info[2] == p.JOINT_REVOLUTE:
            index[info[1].decode()] = j
        elif p.getDynamicsInfo(body, j)[0] == 1.0 and info[12].decode() in FRAMES:
            # PyBullet gives links without <inertial> 1 kg and 1 kg·m²; ours are massless frames.
            p.changeDynamics(body, j, mass=1e-9, localInertiaDiagonal=[1e-12] * 3)
    assert sorted(index) == sorted(names), "clip and URDF joints differ"
    joints = [index[n] for n in names]
    gains = load_gains(args.body, names)
    kp = [gains[n]["kp"] for n in names]
    kd = [gains[n]["kd"] for n in names]
    fmax = [[gains[n]["max_torque"]] for n in names]
    # Turn off the default velocity motors so only the PD acts.
    p.setJointMotorControlArray(body, joints, p.VELOCITY_CONTROL, forces=[0.0] * len(joints))

    sample = sampler(clip)

    q0, _ = sample(0.0)
    for j, q in zip(joints, q0):
        p.resetJointState(body, j, q)

    def run(steps, start):
        err = 0.0
        for s in range(start, start + steps):
            q, v = sample((s + 1) / 240.0)
            p.setJointMotorControlMultiDofArray(
                body, joints, p.STABLE_PD_CONTROL,
                targetPositions=[[x] for x in q], targetVelocities=[[x] for x in v],
                positionGains=kp, velocityGains=kd, forces=fmax)
            p.stepSimulation()
            if s % 50 == 0:
                states = p.getJointStates(body, joints)
                err += sum(abs(st[0] - x) for st, x in zip(states, q)) / len(q)
        return err

    run(args.steps // 10 + 1, 0)
    start = time.perf_counter()
    err = run(args.steps, args.steps // 10 + 1)
    wall = time.perf_counter() - start
    rate = args.steps / wall
    # PyBullet prints URDF warnings on stdout without a newline: start a fresh line.
    print("\n" + json.dumps({
        "engine": f"pybullet {p.getAPIVersion()}",
        "physics_steps_per_s": rate,
        "step_us": wall * 1e6 / args.steps,
        "steps": args.steps,
        "dofs": len(joints),
        "physics_hz": 240.0,
        "real_time_factor": rate / 240.0,
        "clip": clip["name"],
        "mean_tracking_error_rad": err / math.ceil(args.steps / 50),
    }))


if __name__ == "__main__":
    main()
