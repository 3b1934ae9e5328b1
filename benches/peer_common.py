"""What the peer-engine scripts (pybullet_compare.py, mujoco_compare.py) share with signbot:
the body description's gains and the clip's sampling."""

import fnmatch

import yaml


def load_gains(body_path, names):
    """kp, kd and torque limit of each joint, from the body description's classes (the same
    `*` patterns and `{side}` expansion as src/model/body.rs)."""
    body = yaml.safe_load(open(body_path))
    sides = body.get("sides", [])
    out = {}
    for spec in body["classes"].values():
        for pattern in spec["joints"]:
            expanded = [pattern.replace("{side}", s) for s in sides] if "{side}" in pattern else [pattern]
            for pat in expanded:
                for n in names:
                    if fnmatch.fnmatchcase(n, pat):
                        out[n] = spec
    missing = [n for n in names if n not in out]
    if missing:
        raise SystemExit(f"{body_path}: no class for {missing}")
    return out


def sampler(clip):
    """`sample(t) -> (pose, velocity)` of a signbot clip: linear between frames, looped or held
    at the ends as the clip says (as src/motion does)."""
    fps, frames = clip["fps"], clip["frames"]
    wrap = clip["loop"] == "wrap"
    n = len(frames)

    def sample(t):
        x = t * fps
        if wrap:
            x %= n
            i = int(x)
            k = (i + 1) % n
        else:
            x = min(max(x, 0.0), n - 1)
            i = min(int(x), n - 2) if n > 1 else 0
            k = min(i + 1, n - 1)
        w = x - i
        a, b = frames[i], frames[k]
        return [u + (v - u) * w for u, v in zip(a, b)], [(v - u) * fps for u, v in zip(a, b)]

    return sample
