#!/usr/bin/env python3
"""PyBullet stepping the paper authors' whole-body model, for the speed comparison in README.

    pip install pybullet
    python3 benches/pybullet_authors_model.py ../shared/data/whole_upper_humanoid.urdf

Loaded as the authors do (Y up, scale 0.25), root pinned to the world by a fixed constraint
(PyBullet's stable PD needs a floating base), every joint held by stable PD at the paper's
gains (spherical joints as shoulders, 400/8; revolute joints 50/0.5), 240 Hz, one step per call.
"""

import json
import sys
import time

import pybullet as p


def main():
    urdf = sys.argv[1]
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 5000
    p.connect(p.DIRECT)
    p.setGravity(0, -9.81, 0)
    p.setTimeStep(1.0 / 240.0)
    body = p.loadURDF(urdf, [0, 0.9, 0], globalScaling=0.25, useFixedBase=False,
                      flags=p.URDF_MAINTAIN_LINK_ORDER)
    p.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [0, 0.9, 0])
    idx, tp, tv, kp, kd, fm = [], [], [], [], [], []
    dofs = 0
    for j in range(p.getNumJoints(body)):
        kind = p.getJointInfo(body, j)[2]
        if kind == p.JOINT_SPHERICAL:
            idx.append(j), tp.append([0, 0, 0, 1]), tv.append([0, 0, 0])
            kp.append(400.0), kd.append(8.0), fm.append([100.0] * 3)
            dofs += 3
        elif kind == p.JOINT_REVOLUTE:
            idx.append(j), tp.append([0.3]), tv.append([0.0])
            kp.append(50.0), kd.append(0.5), fm.append([50.0])
            dofs += 1
    # Switch the default motors off, as DeepMimic does before using stable PD.
    p.setJointMotorControlMultiDofArray(body, idx, p.POSITION_CONTROL, targetPositions=tp,
                                        forces=[[0.0] * len(f) for f in fm])

    def run(n):
        for _ in range(n):
            p.setJointMotorControlMultiDofArray(
                body, idx, p.STABLE_PD_CONTROL, targetPositions=tp, targetVelocities=tv,
                positionGains=kp, velocityGains=kd, forces=fm)
            p.stepSimulation()

    run(steps // 10)
    start = time.perf_counter()
    run(steps)
    rate = steps / (time.perf_counter() - start)
    print(json.dumps({"engine": "pybullet", "model": urdf, "joints": len(idx), "dofs": dofs,
                      "physics_steps_per_s": rate, "steps": steps}))


if __name__ == "__main__":
    main()
