#!/usr/bin/env python3
"""A robot signbot did not simulate: MuJoCo on the robot's URDF behind ros2_control's topics,
over real ROS 2 (rclpy), in real time.

MuJoCo loads the body's URDF (visuals and collisions dropped: no meshes needed, inertials
kept; the root link fixed to the world, gravity on, contacts off) and makes every joint signbot
drives a MuJoCo position servo stepped at 1 kHz by MuJoCo, with the body description's actuator
model: each class's gains, torque limit, rotor armature and friction (MuJoCo's own
`frictionloss` and joint `damping`), and its servo's command latency, joint-state rate and
joint-state latency. Like a robot under ros2_control it takes
`std_msgs/Float64MultiArray` on `/forward_position_controller/commands` (the forward
controller; joints in the order `signbot model --json` lists them, the node's `joints`) and
publishes `sensor_msgs/JointState` on `/joint_states` at the servo's state rate, the joint_state_broadcaster's
topic. A profile changes the servo from the body description's gains:

    nominal  the body description's actuator model
    stiff    3x the gains, commands applied 2 ms after they arrive
    soft     0.6x the gains, commands applied 20 ms after they arrive

Run it beside `signbot --body gr1t2 serve --plant ros`, both in one network namespace:

    DIR/bin/python benches/mujoco_robot.py --body gr1t2 --profile soft

DIR is a venv from `scripts/ros2-env` with `mujoco` installed into it. On SIGINT or SIGTERM
(or after --seconds) it prints one JSON object: steps, how many started late, commands taken
and refused, and the joints furthest from their last command. It prints `ready` first, once its
topics are up. It keeps real time only on an otherwise idle machine: the node and this script
each want a core.
"""

import argparse
import json
import re
import signal
import subprocess
import sys
import threading
import time
from collections import deque
from pathlib import Path

PROFILES = {
    "nominal": {"gain": 1.0, "latency_s": None},
    "stiff": {"gain": 3.0, "latency_s": 0.002},
    "soft": {"gain": 0.6, "latency_s": 0.020},
}
ROOT = Path(__file__).resolve().parent.parent


def body_description(signbot, body):
    """The joints signbot drives on `body` with their classes' gains and motor data, and the
    body's servo (`signbot model --json`)."""
    out = subprocess.run([signbot, "--body", body, "model", "--json"], check=True,
                         capture_output=True, text=True).stdout
    model = json.loads(out)
    return model["joints"], model.get("servo") or {}


def build_model(urdf_path, joints, profile, armature=None):
    """The MuJoCo model: the URDF with a position servo on each of `joints`."""
    import mujoco

    text = Path(urdf_path).read_text()
    # MuJoCo would look for every mesh; the inertials are what the dynamics need.
    text = re.sub(r"<(visual|collision)\b.*?</\1>", "", text, flags=re.S)
    spec = mujoco.MjSpec.from_string(text)
    spec.option.timestep = 0.001
    # The servos' damping taken implicitly, as MuJoCo's robot models do: a finger link of a
    # few grams under a 5 N m/rad servo is otherwise unstable at 1 kHz without armature.
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    gain = PROFILES[profile]["gain"]
    by_name = {j.name: j for j in spec.joints}
    missing = [j["name"] for j in joints if j["name"] not in by_name]
    if missing:
        raise SystemExit(f"{urdf_path}: MuJoCo has no joint {missing[0]} (of {len(missing)} missing)")
    for j in joints:
        mj_joint = by_name[j["name"]]
        mj_joint.armature = (j.get("armature") or 0.0) if armature is None else armature
        mj_joint.frictionloss = j.get("coulomb_friction") or 0.0
        # MuJoCo 4.2 keeps a joint's damping as a vector whose first entry is the viscous one.
        mj_joint.damping = [j.get("viscous_friction") or 0.0, 0.0, 0.0]
        # MuJoCo takes a URDF joint's effort limit as a cap on actuator force at the joint; the
        # hands' URDF states 0 there. The servo's own limit (below) is the one that holds.
        mj_joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
        act = spec.add_actuator()
        act.name = j["name"]
        act.target = j["name"]
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=j["kp"] * gain, kv=j["kd"] * gain)
        act.forcelimited = True
        act.forcerange = [-j["max_torque"], j["max_torque"]]
    model = spec.compile()
    return model


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--body", default="gr1t2", help="a built-in body: gr1t2 or g1")
    ap.add_argument("--urdf", help="the robot's URDF (default: urdf/robots/BODY.urdf)")
    ap.add_argument("--signbot", default=str(ROOT / "target/debug/signbot"))
    ap.add_argument("--profile", choices=sorted(PROFILES), default="nominal")
    ap.add_argument("--armature", type=float, default=None,
                    help="rotor armature of every joint (kg m^2); default: the body description's")
    ap.add_argument("--state-rate", type=float, default=None,
                    help="/joint_states rate (Hz); default: the body's servo's, else 500")
    ap.add_argument("--seconds", type=float, default=0.0, help="stop after this long (0: on a signal)")
    args = ap.parse_args()

    import mujoco
    import numpy as np
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    joints, servo = body_description(args.signbot, args.body)
    names = [j["name"] for j in joints]
    model = build_model(args.urdf or ROOT / "urdf/robots" / f"{args.body}.urdf", joints, args.profile,
                        args.armature)
    data = mujoco.MjData(model)
    qadr = np.array([model.jnt_qposadr[model.joint(n).id] for n in names])
    vadr = np.array([model.jnt_dofadr[model.joint(n).id] for n in names])
    act = np.array([model.actuator(n).id for n in names])
    mujoco.mj_forward(model, data)
    data.ctrl[act] = data.qpos[qadr]  # hold where it starts

    latency = PROFILES[args.profile]["latency_s"]
    if latency is None:
        latency = servo.get("command_latency_s", 0.0)
    state_rate = args.state_rate or servo.get("state_rate_hz", 500.0)
    state_latency = servo.get("state_latency_s", 0.0)
    measured = deque()  # (time, positions, velocities, efforts): what /joint_states reports, late
    pending = deque()  # (due, command), in arrival order
    lock = threading.Lock()
    seen = {"commands": 0, "refused": 0}

    rclpy.init()
    node = Node("mujoco_robot")

    def on_command(m):
        if len(m.data) != len(names):
            seen["refused"] += 1
            node.get_logger().warn(f"refused a command of {len(m.data)} values; the robot has {len(names)} joints",
                                   throttle_duration_sec=1.0)
            return
        with lock:
            pending.append((time.monotonic() + latency, np.asarray(m.data, dtype=float)))
        seen["commands"] += 1

    node.create_subscription(Float64MultiArray, "/forward_position_controller/commands", on_command, 10)
    pub = node.create_publisher(JointState, "/joint_states", 10)
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin = threading.Thread(target=executor.spin)
    spin.start()

    print("ready", flush=True)
    stop = threading.Event()
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda *_: stop.set())
    dt = model.opt.timestep
    publish_every = max(1, round(1.0 / (state_rate * dt)))
    steps = late = 0
    t0 = time.monotonic()
    msg = JointState()
    msg.name = names
    while not stop.is_set() and (args.seconds <= 0 or steps * dt < args.seconds):
        due = t0 + steps * dt
        now = time.monotonic()
        if now < due:
            time.sleep(due - now)
        elif now - due > dt:
            late += 1
        with lock:
            while pending and pending[0][0] <= time.monotonic():
                data.ctrl[act] = pending.popleft()[1]
        mujoco.mj_step(model, data)
        steps += 1
        if steps % publish_every == 0:
            measured.append((steps * dt, data.qpos[qadr].tolist(), data.qvel[vadr].tolist(),
                             data.actuator_force[act].tolist()))
        # A joint state goes out once it is state_latency old.
        while measured and measured[0][0] <= steps * dt - state_latency + 1e-9:
            _, msg.position, msg.velocity, msg.effort = measured.popleft()
            msg.header.stamp = node.get_clock().now().to_msg()
            pub.publish(msg)
    # Where the servo is furthest from its last command: sag under gravity, or a joint the
    # robot cannot reach.
    err = data.ctrl[act] - data.qpos[qadr]
    worst = np.argsort(-np.abs(err))[:3]
    json.dump({"worst_errors_rad": {names[i]: round(float(err[i]), 4) for i in worst}, "body": args.body, "profile": args.profile, "steps": steps, "late_steps": late,
               "seconds": round(time.monotonic() - t0, 3), **seen}, sys.stdout)
    print()
    executor.shutdown()
    spin.join()
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
