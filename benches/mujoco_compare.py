#!/usr/bin/env python3
"""MuJoCo side of the physics benchmark: the same URDF, gains, torque limits, clip and rate.

    pip install mujoco pyyaml
    python3 benches/mujoco_compare.py CLIP.json [--steps 20000] [--repeats 3] [--cpu 0]

CLIP.json is a signbot clip (for example `signbot import deepmimic
../shared/data/tuning_motion_whole.json -o tuning.json`). MuJoCo loads the URDF itself (fixed
root, massless frames fused into their bodies, joint limits on, contacts off, gravity on,
240 Hz, `implicitfast` integrator). Each hinge gets a position actuator with its class's kp as
gain and kd as damping and ±max_torque as force range; its control is
`q* + (kd / kp) q̇*`, so the actuator force is `kp (q* − q) + kd (q̇* − q̇)`, signbot's servo law
(signbot's is implicit in both terms, MuJoCo's in the damping only).

Two timings, each a median over `--repeats` after a warm-up, on one pinned CPU:
- `mj_step`: one `mujoco.mj_step` per physics step from Python, setting the controls and
  reading qpos/qvel each step (as signbot's loop does);
- `rollout`: `mujoco.rollout` over the precomputed controls, no Python per step.
It prints one JSON object with `signbot bench --json`'s field names, plus the mean tracking
error against the clip, so the two engines can be seen to do the same work.
"""

import argparse
import json
import os
import sys
import statistics
import time

import numpy as np
import mujoco
from mujoco import rollout

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from peer_common import load_gains, sampler  # noqa: E402
ROOT = os.path.dirname(HERE)
HZ = 240.0


def build(urdf, body_path, names, joint_limits=True, force_limits=True):
    spec = mujoco.MjSpec.from_file(urdf)
    spec.option.timestep = 1.0 / HZ
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    if not joint_limits:
        spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_LIMIT
    gains = load_gains(body_path, names)
    for n in names:
        g = gains[n]
        act = spec.add_actuator()
        act.name = n
        act.target = n
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=g["kp"], kv=g["kd"])
        if force_limits:
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-g["max_torque"], g["max_torque"]]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    model = spec.compile()
    return model, gains


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("clip")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cpu", type=int, default=0, help="CPU to pin to (-1: no pinning)")
    ap.add_argument("--body", default=os.path.join(ROOT, "urdf/signbot.body.yaml"))
    ap.add_argument("--urdf", default=os.path.join(ROOT, "urdf/signbot.urdf"))
    ap.add_argument("--no-joint-limits", action="store_true",
                    help="disable MuJoCo's joint limits (mjDSBL_LIMIT), to see what they cost")
    ap.add_argument("--no-force-limits", action="store_true",
                    help="actuators without force ranges, to see what they cost")
    args = ap.parse_args()
    if args.cpu >= 0:
        os.sched_setaffinity(0, {args.cpu})

    clip = json.load(open(args.clip))
    names = clip["joints"]
    model, gains = build(args.urdf, args.body, names,
                         not args.no_joint_limits, not args.no_force_limits)
    hinges = [model.joint(n) for n in names]
    assert all(j.type[0] == mujoco.mjtJoint.mjJNT_HINGE for j in hinges)
    qadr = np.array([j.qposadr[0] for j in hinges])
    vadr = np.array([j.dofadr[0] for j in hinges])
    act = np.array([model.actuator(n).id for n in names])
    lead = np.array([gains[n]["kd"] / gains[n]["kp"] for n in names])
    lower = np.array([model.jnt_range[j.id][0] for j in hinges])
    upper = np.array([model.jnt_range[j.id][1] for j in hinges])

    sample = sampler(clip)

    warm = args.steps // 10 + 1
    total = warm + args.steps
    targets = np.empty((total, len(names)))
    ctrl = np.zeros((total, model.nu))
    for s in range(total):
        q, v = sample((s + 1) / HZ)
        targets[s] = np.clip(q, lower, upper)
        ctrl[s, act] = targets[s] + lead * v

    data = mujoco.MjData(model)

    def reset():
        mujoco.mj_resetData(model, data)
        data.qpos[qadr] = np.clip(sample(0.0)[0], lower, upper)
        mujoco.mj_forward(model, data)

    # Active constraints (joint limits) per step, counted in the untimed warm-ups only.
    constraints = [0, 0]

    def run_steps(lo, hi, count=False):
        err, samples = 0.0, 0
        for s in range(lo, hi):
            data.ctrl[:] = ctrl[s]
            mujoco.mj_step(model, data)
            if count:
                constraints[0] += data.nefc
                constraints[1] += 1
            q, qd = data.qpos[qadr], data.qvel[vadr]
            if s % 50 == 0:
                err += float(np.abs(q - targets[s]).mean())
                samples += 1
            del qd
        return err, samples

    step_rates, err = [], 0.0
    for _ in range(args.repeats):
        reset()
        run_steps(0, warm, count=True)
        start = time.perf_counter()
        err, samples = run_steps(warm, total)
        step_rates.append(args.steps / (time.perf_counter() - start))
    err /= max(samples, 1)

    rollout_rates = []
    with rollout.Rollout(nthread=0) as r:
        for _ in range(args.repeats):
            reset()
            state0 = np.empty(mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
            mujoco.mj_getState(model, data, state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
            r.rollout(model, data, state0[None, :], ctrl[None, :warm])
            start = time.perf_counter()
            r.rollout(model, data, state0[None, :], ctrl[None, :])
            rollout_rates.append(total / (time.perf_counter() - start))

    rate = statistics.median(step_rates)
    print(json.dumps({
        "engine": f"mujoco {mujoco.__version__}",
        "physics_steps_per_s": rate,
        "physics_steps_per_s_runs": step_rates,
        "rollout_steps_per_s": statistics.median(rollout_rates),
        "rollout_steps_per_s_runs": rollout_rates,
        "step_us": 1e6 / rate,
        "steps": args.steps,
        "repeats": args.repeats,
        "pinned_cpu": args.cpu,
        "dofs": len(names),
        "physics_hz": HZ,
        "real_time_factor": rate / HZ,
        "clip": clip["name"],
        "mean_tracking_error_rad": err,
        "mean_active_constraints_warmup": constraints[0] / max(constraints[1], 1),
        "nv": model.nv,
        "nbody": model.nbody,
    }))


if __name__ == "__main__":
    main()
