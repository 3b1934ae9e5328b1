#!/usr/bin/env python3
"""Retargeting against the learned policy on robots signbot did not simulate: per body, robot
and sign, the mean reward per step (1.0 = perfect) that the node measures from the robot's own
joint states, as `signbot call perform` reports it.

Robots: `benches/mujoco_robot.py` with each servo profile (stiff, nominal, soft), and
`signbot mock-robot --lag 0.02` (a kinematic robot with a 20 ms first-order lag). For each
robot the node (`signbot --body B serve --plant ros`) runs twice, with `robot.use_policies`
false and true; a sign with no policy for the body plays by retargeting in both (its cell
says so). Run it in a private network namespace, on an otherwise idle machine (the robot
steps in real time):

    ../shared/tools/netns-run target/ros2-jazzy/bin/python benches/robot_matrix.py [--json]

It prints a Markdown table (or one JSON object): per cell retargeting / policy, and per MuJoCo
robot the share of its 1 kHz steps that started more than a step late (Python's loop on a
machine that also runs the node: 8-16% here when idle, and twice the same scores within 0.01).

`--identify` first runs `signbot identify` on each robot and retargets through the fitted servo.

`--robots yours` starts no robot: it measures the robot already running under ros2_control on
this ROS domain (`--domain`, its joint_state_broadcaster and forward position controller on
the default topics), the check to run on your own robot before switching `robot.use_policies`
on (README, "A robot under the loop"). The robot moves: clear its workspace first.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SIGNS = ["above", "snow", "father", "mother", "yes", "J-O-H-N"]
ROBOTS = ["stiff", "nominal", "soft", "lag"]


def start(cmd, what, env, log):
    """Starts `cmd`, its log lines going to the file `log` (a pipe nobody reads would stall
    it once full), and waits for its `ready` line."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=open(log, "w"), text=True, env=env, cwd=ROOT)
    p.log = log
    line = p.stdout.readline()
    if "ready" not in line:
        p.kill()
        raise SystemExit(f"{what} did not start: {line}{tail(log)}")
    return p


def tail(log):
    """The end of a log file."""
    return Path(log).read_text(errors="replace")[-2000:]


def stop(p):
    """Stops `p` as Ctrl-C does; what it printed after `ready`."""
    p.send_signal(signal.SIGINT)
    try:
        out, _ = p.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
        out, _ = p.communicate()
    return out


def perform(signbot, body, sign, env):
    """The node's answer to one request, retried while the robot is not ready yet."""
    deadline = time.monotonic() + 30
    while True:
        out = subprocess.run([signbot, "--body", body, "call", "perform", sign, "--json"], capture_output=True,
                             text=True, env=env, cwd=ROOT)
        answer = json.loads(out.stdout) if out.stdout.strip() else {"success": False, "message": out.stderr}
        if "not ready" not in answer.get("message", "") or time.monotonic() > deadline:
            return answer
        time.sleep(0.5)


def cell(answer):
    """Mean reward per step over the request's signs (letters of a word each count), and the
    controller that played them."""
    if not answer.get("success"):
        return {"error": answer.get("message", "?")}
    scores = answer["scores"]
    steps = sum(s["steps"] for s in scores)
    return {"mean_reward": sum(s["score"] for s in scores) / steps,
            "controllers": sorted({s["controller"] for s in scores})}


def describe_servo(servo):
    """An identified servo in a few words."""
    if servo is None:
        return "as described"
    trip = f"{1e3 * servo['latency_s']:.1f} ms round trip"
    if servo.get("kinematic_lag_s") is not None:
        return f"lag {1e3 * servo['kinematic_lag_s']:.1f} ms, {trip}"
    classes = "".join(f", {c} x{f:.2f}" for c, f in sorted(servo.get("classes", {}).items()))
    return f"gain x{servo['gain']:.2f}{classes}, {trip}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bodies", default="gr1t2,g1")
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--signs", default=",".join(SIGNS))
    ap.add_argument("--signbot", default=str(ROOT / "target/debug/signbot"))
    ap.add_argument("--domain", type=int, default=70)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-servo-lead", action="store_true",
                    help="retarget without commanding each joint ahead by its servo's lag (retarget.servo_lead: false)")
    ap.add_argument("--no-inverse-dynamics", action="store_true",
                    help="retarget with the servo lead alone, not through the servo's inverse (retarget.inverse_dynamics: false)")
    ap.add_argument("--identify", action="store_true",
                    help="before each robot's runs, identify its servo (`signbot identify`) and retarget through the fit (retarget.servo)")
    args = ap.parse_args()
    env = dict(os.environ, ROS_DOMAIN_ID=str(args.domain))
    signs = args.signs.split(",")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        def write_configs(servo=None):
            """The node's parameters files, with use_policies off and on; `servo` is an
            identified servo (`retarget.servo`), or the description's."""
            fit = "" if servo is None else "      servo: " + json.dumps(servo) + "\n"
            for use in (False, True):
                Path(tmp, f"policies-{use}.yaml").write_text(
                    f"signbot:\n  ros__parameters:\n    robot:\n      use_policies: {str(use).lower()}\n"
                    f"    retarget:\n      servo_lead: {str(not args.no_servo_lead).lower()}\n"
                    f"      inverse_dynamics: {str(not args.no_inverse_dynamics).lower()}\n" + fit)

        write_configs()
        for body in args.bodies.split(","):
            for robot in args.robots.split(","):
                if robot == "yours":
                    cmd = None
                elif robot == "lag":
                    cmd = [args.signbot, "--body", body, "mock-robot", "--lag", "0.02"]
                else:
                    cmd = [sys.executable, str(ROOT / "benches/mujoco_robot.py"), "--body", body, "--profile", robot,
                           "--signbot", args.signbot]
                r = start(cmd, f"the {robot} {body}", env, Path(tmp, "robot.log")) if cmd else None
                try:
                    if args.identify:
                        out = subprocess.run([args.signbot, "--body", body, "identify", "--json"], capture_output=True,
                                             text=True, env=env, cwd=ROOT)
                        if out.returncode != 0:
                            raise SystemExit(f"identifying the {robot} {body} failed: {out.stderr[-2000:]}")
                        seen = json.loads(out.stdout)
                        results[f"{body}/{robot}/identified"] = seen["servo"]
                        print(f"{body}/{robot}/identified", seen["servo"], seen["fit"]["rms_rad"], file=sys.stderr)
                        write_configs(seen["servo"])
                    for use in (False, True):
                        node = start([args.signbot, "--body", body, "--config", str(Path(tmp, f"policies-{use}.yaml")),
                                      "serve", "--plant", "ros"], "the node", env, Path(tmp, "node.log"))
                        try:
                            for sign in signs:
                                key = f"{body}/{robot}/{sign}/{'policy' if use else 'retarget'}"
                                results[key] = cell(perform(args.signbot, body, sign, env))
                                if r and r.poll() is not None:
                                    raise SystemExit(f"the {robot} {body} exited ({r.returncode}): {tail(r.log)}")
                                print(key, results[key], file=sys.stderr)
                        finally:
                            stop(node)
                finally:
                    out = stop(r) if r else ""
                if robot not in ("lag", "yours"):
                    # The MuJoCo robot's own count of steps that started late.
                    seen = json.loads(out.strip().splitlines()[-1])
                    results[f"{body}/{robot}/late_steps"] = seen["late_steps"] / seen["steps"]
    if args.json:
        print(json.dumps(results))
        return
    extra = " identified servo |" if args.identify else ""
    print("| body | robot | " + " | ".join(signs) + " | robot steps late |" + extra)
    print("|---|---|" + "---|" * (len(signs) + 1 + bool(extra)))
    for body in args.bodies.split(","):
        for robot in args.robots.split(","):
            row = []
            for sign in signs:
                a, b = (results[f"{body}/{robot}/{sign}/{c}"] for c in ("retarget", "policy"))
                if "error" in a or "error" in b:
                    row.append("error: " + a.get("error", b.get("error", ""))[:40])
                elif b["controllers"] == ["retarget"]:
                    row.append(f"{a['mean_reward']:.3f} (no policy)")
                else:
                    row.append(f"{a['mean_reward']:.3f} / {b['mean_reward']:.3f}")
            late = results.get(f"{body}/{robot}/late_steps")
            row.append("" if late is None else f"{100 * late:.1f}%")
            if args.identify:
                row.append(describe_servo(results[f"{body}/{robot}/identified"]))
            print(f"| {body} | {robot} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
