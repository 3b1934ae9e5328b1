#!/usr/bin/env python3
"""Run the authors' PyBullet env (tfederico/MimicTest, whole-body upper humanoid) on the
tuning clip with the "ideal retargeting" controller (PD target = Frames[frameNext], target
velocity 0, STABLE_PD via their computeAndApplyPDForces), and dump per-step traces.

Replicates deep_mimic/gym_env/deep_mimic_env_whole.py:main() / WholeDeepBulletEnv.step():
  reward = internal_env.calc_reward()          (before the action)
  internal_env.set_action(unscale(scale(a)))
  internal_env.update(1/240)                   (kin reset to t+dt, PD, one stepSimulation)
  internal_env.record_state()
gym / torch / pytorch3d are not installed: gym and torch are stubbed (only used for
registration / an unused function); pytorch3d.quaternion_to_axis_angle (v0.7.x formula,
float32 as torch.tensor(list) gives) is re-implemented in numpy.

Usage: python3 benches/authors_env_trace.py --repo MIMICTEST_DIR [--steps 2000] [--f64]
           [--out trace]   (writes trace.npz and trace.json; needs `pip install pybullet numpy`)

MIMICTEST_DIR is a checkout of github.com/tfederico/MimicTest (its data/ and deep_mimic/).
Compare with signbot's `evaluate --trace` by benches/compare_authors_trace.py.
"""
import sys, types, math, json, argparse, os, time
import numpy as np

_pre = argparse.ArgumentParser(add_help=False)
_pre.add_argument("--repo", required=True, help="a checkout of tfederico/MimicTest")
REPO = os.path.abspath(_pre.parse_known_args()[0].repo)
sys.path.insert(0, REPO)

# ---- stubs for modules that are imported but not needed --------------------------------
gym = types.ModuleType("gym"); gym.Env = object
reg = types.ModuleType("gym.envs.registration")
class _Reg: env_specs = {}
reg.registry = _Reg(); reg.register = lambda *a, **k: None
reg.make = reg.spec = lambda *a, **k: None
envs = types.ModuleType("gym.envs"); envs.registration = reg; gym.envs = envs
sys.modules.update({"gym": gym, "gym.envs": envs, "gym.envs.registration": reg,
                    "torch": types.ModuleType("torch")})

from pybullet_utils.arg_parser import ArgParser
import data as pybullet_data
from deep_mimic.env.pybullet_deep_mimic_env_whole import PyBulletDeepMimicEnv, InitializationStrategy
from deep_mimic.env import humanoid_stable_pd_upper_whole as H

ap = argparse.ArgumentParser(parents=[_pre])
ap.add_argument("--steps", type=int, default=2000)
ap.add_argument("--f64", action="store_true", help="quaternion->axis-angle in float64 instead of float32")
ap.add_argument("--out", default="trace")
ap.add_argument("--no-json", action="store_true")
ap.add_argument("--closest-every", type=int, default=10, help="every K steps: min distance between hand-link pairs (getClosestPoints, 5 cm range); 0=off")
args = ap.parse_args()


def quaternion_to_axis_angle(q):
    """pytorch3d.transforms.quaternion_to_axis_angle (0.7.x), q = (w, x, y, z)."""
    dt = np.float64 if args.f64 else np.float32
    q = np.asarray(q, dtype=dt)
    norms = np.sqrt(np.sum(q[1:] * q[1:], dtype=dt), dtype=dt)
    half = np.arctan2(norms, q[0]).astype(dt)
    angles = (dt(2) * half).astype(dt)
    if abs(angles) < 1e-6:
        s = dt(0.5) - (angles * angles) / dt(48)
    else:
        s = np.sin(half).astype(dt) / angles
    return (q[1:] / dt(s)).astype(dt).tolist()


DOFS = [4, 4, 4, 1, 4, 4, 1] + [1] * 16 + [4, 1, 4, 4, 1] + [1] * 16
SKIP = [2, 3, 4, 23, 24, 25]


def ideal_action(env):
    """Exactly the harness of gym_env/deep_mimic_env_whole.py main(): Frames[frameNext][8:]."""
    action = env._mocapData._motion_data['Frames'][env._humanoid._frameNext][8:]
    angle_axis = []
    base_index = 0
    for i, dof in enumerate(DOFS):
        if i not in SKIP:
            a = action[base_index:base_index + dof]
            if dof == 4:
                a = quaternion_to_axis_angle(a)
                norm = math.sqrt(sum([b * b for b in a]))
                a = [b / norm for b in a]
                a = [norm] + a
            angle_axis.append(a)
        base_index += dof
    return [x for a in angle_axis for x in a]


# ---- build env exactly as WholeDeepMimicSignerBulletEnv(test_mode=True) ----------------
arg_parser = ArgParser()
assert arg_parser.load_file(pybullet_data.getDataPath() + "/args/run_humanoid3d_tuning_motion_whole_args.txt")
dt = 1. / 240
env = PyBulletDeepMimicEnv(arg_parser=arg_parser, enable_draw=False, time_step=dt,
                           init_strategy=InitializationStrategy.START, use_com_reward=False)
env.reset(); env.record_state(-1)   # gym __init__ -> reset()
env.reset(); env.record_state(-1)   # main() -> env.reset()
act_off = env.build_action_offset(-1); act_scale = env.build_action_scale(-1)
mean = -act_off; std = 1. / act_scale

hum = env._humanoid
pb = env._pybullet_client
sim, kin = hum._sim_model, hum._kin_model
nj = pb.getNumJoints(sim)
names = [pb.getJointInfo(sim, j)[1].decode() for j in range(nj)]
jtype = [pb.getJointInfo(sim, j)[2] for j in range(nj)]

BODY = list(range(H.rightWrist)) + list(range(H.leftHip, H.leftWrist))            # as in getReward
HANDS = list(range(H.rightWrist, H.rightPinkyDistal + 1)) + list(range(H.leftWrist, H.leftPinkyDistal + 1))
EE = list(hum._end_effectors)
FINGERS = [j for j in HANDS if j not in (H.rightWrist, H.leftWrist)]
HANDSET = set(HANDS)
BODY_REPORT = [j for j in BODY if jtype[j] != pb.JOINT_FIXED]   # chest, neck, shoulders, elbows

# index of each joint's PD target inside desiredPose (dofIndex in computeAndApplyPDForces)
pd_idx = {}
d = 7
for k, j in enumerate(hum._jointIndicesAll):
    pd_idx[j] = d; d += hum._jointDofCounts[k]

# interpolator pose index of 1-dof hand joints in GetPose()/GetVelocities() order (for ref cross-check)

N = args.steps
rec = dict(
    step=np.zeros(N, int), t=np.zeros(N), frame=np.zeros(N, int), frame_next_target=np.zeros(N, int),
    frame_fraction=np.zeros(N), steps_since_jump=np.zeros(N, int),
    reward=np.zeros(N), factors=np.zeros((N, 6)), errors=np.zeros((N, 6)),
    hand_q_sim=np.zeros((N, len(HANDS))), hand_qd_sim=np.zeros((N, len(HANDS))),
    hand_q_ref=np.zeros((N, len(HANDS))), hand_qd_ref=np.zeros((N, len(HANDS))),
    hand_q_ref_interp=np.zeros((N, len(HANDS))), hand_qd_ref_interp=np.zeros((N, len(HANDS))),
    hand_q_target=np.zeros((N, len(HANDS))),
    hand_pose_err_sq=np.zeros((N, len(HANDS))), hand_vel_err_sq=np.zeros((N, len(HANDS))),
    body_pose_err_sq=np.zeros((N, len(BODY_REPORT))), body_vel_err_sq=np.zeros((N, len(BODY_REPORT))),
    body_q_sim=np.zeros((N, len(BODY_REPORT), 4)), body_q_ref=np.zeros((N, len(BODY_REPORT), 4)),
    body_q_target=np.zeros((N, len(BODY_REPORT), 4)),
    root_rot_err_sq=np.zeros(N), root_angvel_err_sq=np.zeros(N), root_pos_err_sq=np.zeros(N), root_linvel_err_sq=np.zeros(N),
    root_pos_sim=np.zeros((N, 3)), root_orn_sim=np.zeros((N, 4)), root_pos_ref=np.zeros((N, 3)), root_orn_ref=np.zeros((N, 4)),
    root_linvel_sim=np.zeros((N, 3)), root_angvel_sim=np.zeros((N, 3)), root_linvel_ref=np.zeros((N, 3)), root_angvel_ref=np.zeros((N, 3)),
    ee_pos_sim=np.zeros((N, len(EE), 3)), ee_pos_ref=np.zeros((N, len(EE), 3)),
    contacts_hand_hand=np.zeros(N, int), contacts_hand_otherself=np.zeros(N, int), contacts_hand_plane=np.zeros(N, int),
    contacts_self_total=np.zeros(N, int), contacts_sim_plane=np.zeros(N, int), contacts_world_total=np.zeros(N, int),
    n_dof_at_vel_clamp=np.zeros(N, int), hand_min_pair_dist=np.full(N, np.nan),
    max_abs_qd_all=np.zeros(N), max_abs_qd_finger=np.zeros(N), max_abs_base_vel=np.zeros(N),
)
contact_pairs = {}
FACT = ["body_pose_reward", "body_vel_reward", "hands_pose_reward", "hands_vel_reward", "end_eff_reward", "root_reward"]
ERRS = ["body_pose_err", "body_vel_err", "hands_pose_err", "hands_vel_err", "end_eff_err", "root_err"]

prev_target = None; since = 0
ANC = {}
for j in range(nj):
    a, p_ = set(), pb.getJointInfo(sim, j)[16]
    while p_ >= 0:
        a.add(p_); p_ = pb.getJointInfo(sim, p_)[16]
    ANC[j] = a
min_pair = {}
t0 = time.time()
for i in range(N):
    # ---------------- observe (state at time t, before action) ----------------
    simJS = pb.getJointStatesMultiDof(sim, range(nj))
    kinJS = pb.getJointStatesMultiDof(kin, range(nj))
    rps, ros = pb.getBasePositionAndOrientation(sim)
    rpk, rok = pb.getBasePositionAndOrientation(kin)
    lvs, avs = pb.getBaseVelocity(sim)
    lss = pb.getLinkStates(sim, EE); lsk = pb.getLinkStates(kin, EE)
    # contacts from the last stepSimulation
    cps = pb.getContactPoints(bodyA=sim)
    hh = ho = hp = st = 0
    for c in cps:
        a, b, la, lb = c[1], c[2], c[3], c[4]
        if a == sim and b == sim:
            st += 1
            if la in HANDSET and lb in HANDSET:
                hh += 1
                key = (names[min(la, lb)], names[max(la, lb)]); contact_pairs[key] = contact_pairs.get(key, 0) + 1
            elif la in HANDSET or lb in HANDSET:
                ho += 1
        elif la in HANDSET:
            hp += 1
    rec["contacts_sim_plane"][i] = len(pb.getContactPoints(bodyA=sim, bodyB=env._planeId))
    rec["contacts_world_total"][i] = len(pb.getContactPoints())
    if args.closest_every and i % args.closest_every == 0:
        dmin = np.inf
        for ia, la in enumerate(HANDS):
            for lb in HANDS[ia + 1:]:
                if la in ANC[lb] or lb in ANC[la]:
                    continue   # ancestor pairs: excluded by URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
                for c in pb.getClosestPoints(sim, sim, 0.05, la, lb):
                    if c[8] < dmin:
                        dmin = c[8]; min_pair[i] = (names[la], names[lb])
        rec["hand_min_pair_dist"][i] = dmin

    # ---------------- reward (as gym step: calc_reward first) ----------------
    reward = env.calc_reward(-1)
    ip = hum._poseInterpolator
    ref_pose = ip.GetPose(); ref_vel = ip.GetVelocities()
    ref_blv = list(ip._baseLinVel); ref_bav = list(ip._baseAngVel)
    info_r, info_e = hum._info_rew, hum._info_err
    rec["reward"][i] = reward
    rec["factors"][i] = [info_r[k] for k in FACT]
    rec["errors"][i] = [info_e[k] for k in ERRS]
    rec["step"][i] = i; rec["t"][i] = env.t
    rec["frame"][i] = hum._frame; rec["frame_fraction"][i] = hum._frameFraction

    # ---------------- ideal action: Frames[frameNext] ----------------
    tgt = hum._frameNext
    if prev_target is not None and tgt != prev_target:
        since = 0
    elif prev_target is not None:
        since += 1
    prev_target = tgt
    rec["frame_next_target"][i] = tgt; rec["steps_since_jump"][i] = since
    action = ideal_action(env)
    scaled = (np.asarray(action) - mean) / std          # env.scale_action
    a_unscaled = scaled * std + mean                    # env.unscale_action inside step()
    env.set_action(-1, a_unscaled)
    desired = env.desiredPose

    # ---------------- per-joint logging ----------------
    # reference pose/vel straight from interpolator (joint order = _jointIndicesAll); offsets
    pidx = 7; vidx = 3; ipq = {}; ipv = {}
    for k, j in enumerate(hum._jointIndicesAll):
        n = hum._jointDofCounts[k]
        ipq[j] = ref_pose[pidx:pidx + n]; ipv[j] = ref_vel[vidx:vidx + (3 if n == 4 else 1)]
        pidx += n; vidx += (3 if n == 4 else 1)
    for c, j in enumerate(HANDS):
        qs, vs = simJS[j][0][0], simJS[j][1][0]
        qk, vk = kinJS[j][0][0], kinJS[j][1][0]
        rec["hand_q_sim"][i, c] = qs; rec["hand_qd_sim"][i, c] = vs
        rec["hand_q_ref"][i, c] = qk; rec["hand_qd_ref"][i, c] = vk
        rec["hand_q_ref_interp"][i, c] = ipq[j][0]; rec["hand_qd_ref_interp"][i, c] = ipv[j][0]
        rec["hand_q_target"][i, c] = desired[pd_idx[j]]
        rec["hand_pose_err_sq"][i, c] = (qs - qk) ** 2
        rec["hand_vel_err_sq"][i, c] = (vs - vk) ** 2
    for c, j in enumerate(BODY_REPORT):
        s, k_ = simJS[j], kinJS[j]
        if len(s[0]) == 4:
            dq = pb.getDifferenceQuaternion(s[0], k_[0]); _, ang = pb.getAxisAngleFromQuaternion(dq)
            pe = ang * ang; ve = sum((s[1][m] - k_[1][m]) ** 2 for m in range(3))
            rec["body_q_sim"][i, c] = s[0]; rec["body_q_ref"][i, c] = k_[0]
            rec["body_q_target"][i, c] = desired[pd_idx[j]:pd_idx[j] + 4]
        else:
            pe = (s[0][0] - k_[0][0]) ** 2; ve = (s[1][0] - k_[1][0]) ** 2
            rec["body_q_sim"][i, c, 0] = s[0][0]; rec["body_q_ref"][i, c, 0] = k_[0][0]
            rec["body_q_target"][i, c, 0] = desired[pd_idx[j]]
        rec["body_pose_err_sq"][i, c] = pe; rec["body_vel_err_sq"][i, c] = ve
    rec["root_rot_err_sq"][i] = hum.calcRootRotDiff(ros, rok)
    rec["root_angvel_err_sq"][i] = hum.calcRootAngVelErr(avs, ref_bav)
    rec["root_pos_err_sq"][i] = sum((rps[m] - rpk[m]) ** 2 for m in range(3))
    rec["root_linvel_err_sq"][i] = sum((lvs[m] - ref_blv[m]) ** 2 for m in range(3))
    rec["root_pos_sim"][i] = rps; rec["root_orn_sim"][i] = ros
    rec["root_pos_ref"][i] = rpk; rec["root_orn_ref"][i] = rok
    rec["root_linvel_sim"][i] = lvs; rec["root_angvel_sim"][i] = avs
    rec["root_linvel_ref"][i] = ref_blv; rec["root_angvel_ref"][i] = ref_bav
    rec["ee_pos_sim"][i] = [l[0] for l in lss]; rec["ee_pos_ref"][i] = [l[0] for l in lsk]
    rec["contacts_hand_hand"][i] = hh; rec["contacts_hand_otherself"][i] = ho
    rec["contacts_hand_plane"][i] = hp; rec["contacts_self_total"][i] = st
    allqd = [abs(v) for j in range(nj) for v in simJS[j][1]]
    rec["max_abs_qd_all"][i] = max(allqd) if allqd else 0
    rec["n_dof_at_vel_clamp"][i] = sum(v >= 100.0 - 1e-9 for v in allqd)
    rec["max_abs_qd_finger"][i] = max(abs(simJS[j][1][0]) for j in FINGERS)
    rec["max_abs_base_vel"][i] = max(abs(v) for v in list(lvs) + list(avs))

    # ---------------- apply action, step (env.update), record_state ----------------
    env.update(dt)
    env.record_state(-1)

wall = time.time() - t0
R = rec
score = R["reward"].sum()
print(f"steps={N} wall={wall:.1f}s score={score:.4f} mean={score / N:.5f}")
for k, m in zip(FACT, R["factors"].mean(0)):
    print(f"  {k:20s} {m:.4f}")

# consistency checks: recomputed per-joint sums vs env's errors
bp = R["body_pose_err_sq"].sum(1) + R["root_rot_err_sq"]
bv = R["body_vel_err_sq"].sum(1) + R["root_angvel_err_sq"]
print("check body_pose_err max|diff|", np.abs(bp - R["errors"][:, 0]).max(),
      " body_vel_err", np.abs(bv - R["errors"][:, 1]).max(),
      " hands_pose", np.abs(R["hand_pose_err_sq"].sum(1) - R["errors"][:, 2]).max(),
      " hands_vel", np.abs(R["hand_vel_err_sq"].sum(1) - R["errors"][:, 3]).max())
print("check ee_err", np.abs(((R["ee_pos_sim"] - R["ee_pos_ref"]) ** 2).sum(2).mean(1) - R["errors"][:, 4]).max())
print("kin-model ref vs interpolator: max|dq|", np.abs(R["hand_q_ref"] - R["hand_q_ref_interp"]).max(),
      " max|dqd|", np.abs(R["hand_qd_ref"] - R["hand_qd_ref_interp"]).max())

meta = dict(
    hand_joint_indices=HANDS, hand_joint_names=[names[j] for j in HANDS],
    body_joint_indices=BODY_REPORT, body_joint_names=[names[j] for j in BODY_REPORT],
    body_joint_ndof=[hum._jointDofCounts[hum._jointIndicesAll.index(j)] for j in BODY_REPORT],
    ee_link_indices=EE, ee_link_names=[names[j] for j in EE],
    factor_names=FACT, error_names=ERRS, dt=dt, n_steps=N, score=float(score),
    quat_to_axis_angle_dtype="float64" if args.f64 else "float32",
    hand_min_pair_at_sampled_steps={str(k): v for k, v in min_pair.items()},
    hand_hand_contact_pairs={f"{a}|{b}": n for (a, b), n in sorted(contact_pairs.items(), key=lambda x: -x[1])},
    dynamics={names[j] if j >= 0 else "base": dict(zip(
        ["mass", "lateral_friction", "local_inertia_diagonal", "local_inertial_pos", "local_inertial_orn",
         "restitution", "rolling_friction", "spinning_friction", "contact_damping", "contact_stiffness",
         "body_type", "collision_margin"], pb.getDynamicsInfo(sim, j))) for j in range(-1, nj)},
    joint_damping={names[j]: pb.getJointInfo(sim, j)[6] for j in range(nj)},
    joint_friction={names[j]: pb.getJointInfo(sim, j)[7] for j in range(nj)},
    kp={names[j]: hum._kpOrg[pd_idx[j]] for j in hum._jointIndicesAll},
    kd={names[j]: hum._kdOrg[pd_idx[j]] for j in hum._jointIndicesAll},
)
np.savez_compressed(args.out + ".npz", **R, meta=json.dumps(meta))
if not args.no_json:
    out = {k: v.tolist() for k, v in R.items()}; out["meta"] = meta
    with open(args.out + ".json", "w") as f:
        json.dump(out, f)
print("wrote", args.out + ".npz", "" if args.no_json else args.out + ".json")
