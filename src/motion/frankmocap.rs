//! Import of FrankMocap's `--save_pred_pkl` output: one pickle per video frame,
//! `NNNNN_prediction_result.pkl` in `<out>/mocap/` (frames without a person are missing).
//!
//! Per frame, the first person's SMPL-X body pose (24 joints, axis-angle, SMPL's canonical
//! frame: x to the body's left, y up, z forward; rest pose a T-pose) and MANO hand poses
//! (15 joints per hand, index, middle, pinky, ring, thumb) become signbot joint angles:
//!
//! - chest: Spine1·Spine2·Spine3 composed; neck: Neck·Head composed; the pelvis orientation
//!   (the camera's view of the body) is dropped, since our root is fixed;
//! - arms by direction matching: the upper arm (Collar·Shoulder) and forearm directions fix our
//!   shoulder's three angles and the elbow flexion (the angle between them); the elbow's bend
//!   plane fixes the upper-arm twist (SMPL's own twist when the arm is straight); forearm roll
//!   and the wrist's flexion and deviation take what is left of the hand's orientation;
//! - fingers: the component of each joint's rotation about its flexion axis (abduction about the
//!   palm normal at the knuckles, opposition about the hand's long axis at the thumb base), plus
//!   MANO's mean hand, which FrankMocap adds and does not store. MANO's exact mean is licensed
//!   and not shipped; [`MEAN_HAND`] is a relaxed hand of similar flexion.
//!
//! A hand whose pose is all zeros was not detected in that frame. Missing frames and missing
//! hands are filled by linear interpolation in joint space (held at the ends); the result is
//! smoothed by a zero-phase Gaussian filter of σ frames (default 1), then clamped to the joint
//! limits.

use super::pickle::{self, Value};
use super::{Clip, LoopMode, MotionError};
use crate::model::Model;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

/// Import settings.
#[derive(Clone, Debug)]
pub struct Options {
    /// Frame rate of the video.
    pub fps: f64,
    /// Gaussian smoothing, in frames (0: none).
    pub smooth: f64,
    /// Which detected person to take.
    pub person: usize,
    /// Loop mode of the clip.
    pub loop_mode: LoopMode,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            fps: 30.0,
            smooth: 1.0,
            person: 0,
            loop_mode: LoopMode::None,
        }
    }
}

/// What the import found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Frames in the clip (first to last file number).
    pub frames: usize,
    /// Frame numbers with no file or no person, filled in.
    pub missing_frames: Vec<usize>,
    /// Frames where a hand was not detected: (frame, side).
    pub missing_hands: Vec<(usize, &'static str)>,
    /// Per joint: frames clamped into the limits and the largest excess (rad).
    pub clamped: Vec<(String, usize, f64)>,
}

/// MANO's mean hand, approximated: (spread, MCP, PIP, DIP) flexions added to every finger, and
/// (opposition, CMC, MCP, IP) to the thumb. FrankMocap's zero hand pose is this relaxed hand.
pub const MEAN_HAND: ([f64; 4], [f64; 4]) = ([0.0, 0.15, 0.35, 0.2], [0.3, 0.2, 0.2, 0.1]);

/// Imports the frames in `dir` (or `dir/mocap`).
pub fn import_dir(
    model: &Model,
    dir: &Path,
    opts: &Options,
) -> Result<(Clip, Report), MotionError> {
    let (folder, files) = prediction_files(dir)?;
    if !(opts.fps.is_finite() && opts.fps > 0.0) {
        return Err(bad(
            &folder,
            "fps",
            format!("{} is not a frame rate", opts.fps),
        ));
    }
    let first = files[0].0;
    let count = files.last().expect("non-empty").0 - first + 1;
    if count > 100_000 {
        return Err(bad(
            &folder,
            "frames",
            format!("frame numbers span {count} frames"),
        ));
    }
    let mapping = Mapping::new(model);
    let mut report = Report {
        frames: count,
        ..Report::default()
    };
    let observed = observe_frames(model, &mapping, &files, count, opts, &mut report)?;
    report.missing_frames = (0..count).filter(|&k| !observed.known[k][0]).collect();
    if report.missing_frames.len() == count {
        return Err(bad(
            &folder,
            "frames",
            format!("no frame has person {}", opts.person),
        ));
    }
    let frames = fill_gaps(model, &mapping, &observed, opts.smooth, &mut report);
    let name = dir
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "frankmocap".into());
    let clip = Clip::new(
        &name,
        opts.fps,
        opts.loop_mode,
        model.dof_names(),
        frames,
        &format!("FrankMocap predictions in {}", folder.display()),
    )?;
    Ok((clip, report))
}

/// An unusable value in the file or folder `path` at `place`.
fn bad(path: &Path, place: &str, problem: String) -> MotionError {
    MotionError::Bad {
        path: path.display().to_string(),
        place: place.into(),
        problem,
    }
}

/// The folder holding the predictions, and its prediction files sorted by frame number.
fn prediction_files(dir: &Path) -> Result<(PathBuf, Vec<(usize, PathBuf)>), MotionError> {
    let folder = if dir.join("mocap").is_dir() {
        dir.join("mocap")
    } else {
        dir.to_owned()
    };
    let entries = std::fs::read_dir(&folder)
        .map_err(|source| crate::file::FileError::io(&folder, "list", source))?;
    let mut files: Vec<(usize, PathBuf)> = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some(num) = name.strip_suffix("_prediction_result.pkl") {
            if let Ok(n) = num.parse::<usize>() {
                files.push((n, e.path()));
            }
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(bad(
            &folder,
            "folder",
            "no NNNNN_prediction_result.pkl files".into(),
        ));
    }
    Ok((folder, files))
}

/// Per frame: joint values and which groups are known (body, right hand, left hand).
struct Observed {
    values: Vec<Option<Vec<f64>>>,
    known: Vec<[bool; 3]>,
}

/// Maps each file's person onto joint values, noting undetected hands in the report.
fn observe_frames(
    model: &Model,
    mapping: &Mapping,
    files: &[(usize, PathBuf)],
    count: usize,
    opts: &Options,
    report: &mut Report,
) -> Result<Observed, MotionError> {
    let first = files[0].0;
    let mut values: Vec<Option<Vec<f64>>> = vec![None; count];
    let mut known: Vec<[bool; 3]> = vec![[false; 3]; count];
    for (num, path) in files {
        let Some((body, hands)) = read_person(path, opts)? else {
            continue; // no person detected: filled in later
        };
        let k = num - first;
        let mut q = model.zero_pose();
        mapping.body(&body, &mut q);
        known[k][0] = true;
        for (s, hand) in hands.iter().enumerate() {
            if hand.iter().all(|v| *v == 0.0) {
                report.missing_hands.push((k, ["right", "left"][s]));
            } else {
                mapping.hand(s, hand, &mut q);
                known[k][1 + s] = true;
            }
        }
        values[k] = Some(q);
    }
    Ok(Observed { values, known })
}

/// A person's body pose and (right, left) hand poses, as FrankMocap stores them.
type PersonPose = (Vec<f64>, [Vec<f64>; 2]);

/// The chosen person's body and (right, left) hand poses in one file; `None` if absent.
fn read_person(path: &Path, opts: &Options) -> Result<Option<PersonPose>, MotionError> {
    let bytes = crate::file::read_bytes(path)?;
    let root = pickle::parse(&bytes).map_err(|e| bad(path, "pickle", e.to_string()))?;
    let list = match root.get("pred_output_list") {
        Some(Value::List(l)) => l,
        Some(other) => {
            return Err(bad(
                path,
                "pred_output_list",
                format!("expected a list, found {}", other.kind()),
            ))
        }
        None => {
            return Err(bad(
                path,
                "pred_output_list",
                "missing (is this a FrankMocap prediction?)".into(),
            ))
        }
    };
    let Some(person) = list.get(opts.person) else {
        return Ok(None);
    };
    let field = |key: &str| format!("pred_output_list[{}].{key}", opts.person);
    let body = array(person, "pred_body_pose", &[1, 72])
        .map_err(|p| bad(path, &field("pred_body_pose"), p))?;
    let hands = [
        array(person, "pred_right_hand_pose", &[1, 45])
            .map_err(|p| bad(path, &field("pred_right_hand_pose"), p))?,
        array(person, "pred_left_hand_pose", &[1, 45])
            .map_err(|p| bad(path, &field("pred_left_hand_pose"), p))?,
    ];
    if let Some(i) = body
        .iter()
        .chain(hands[0].iter())
        .chain(hands[1].iter())
        .position(|v| !v.is_finite())
    {
        return Err(bad(
            path,
            &field("pose"),
            format!("value {i} is not a finite number"),
        ));
    }
    Ok(Some((body, hands)))
}

/// Every frame's joint values: gaps filled per DoF, unwrapped, smoothed and clamped.
fn fill_gaps(
    model: &Model,
    mapping: &Mapping,
    observed: &Observed,
    smooth: f64,
    report: &mut Report,
) -> Vec<Vec<f64>> {
    let n = model.ndofs();
    let count = observed.known.len();
    // Fill gaps per DoF from the frames where its group is known.
    let group_of: Vec<usize> = (0..n).map(|d| mapping.part[d]).collect();
    let mut frames = vec![vec![0.0; n]; count];
    for d in 0..n {
        let have: Vec<usize> = (0..count)
            .filter(|&k| observed.known[k][group_of[d]])
            .collect();
        let track = interpolate(model, &observed.values, &have, d);
        let smoothed = gaussian(&unwrap(track), smooth);
        let dof = &model.dofs()[d];
        let (mut clamped, mut worst) = (0, 0.0f64);
        for (k, v) in smoothed.into_iter().enumerate() {
            let c = dof.clamp(v);
            if c != v {
                clamped += 1;
                worst = worst.max((c - v).abs());
            }
            frames[k][d] = c;
        }
        if clamped > 0 {
            report.clamped.push((dof.name.clone(), clamped, worst));
        }
    }
    frames
}

/// DoF `d` in every frame: known in the frames `have`, linear between them, held at the ends.
fn interpolate(model: &Model, values: &[Option<Vec<f64>>], have: &[usize], d: usize) -> Vec<f64> {
    let value = |i: usize| values[i].as_ref().expect("known frames have values")[d];
    (0..values.len())
        .map(|k| match have.binary_search(&k) {
            Ok(_) => value(k),
            Err(pos) => match (pos.checked_sub(1).map(|p| have[p]), have.get(pos)) {
                (Some(a), Some(&b)) => {
                    value(a) + (value(b) - value(a)) * (k - a) as f64 / (b - a) as f64
                }
                (Some(a), None) => value(a),
                (None, Some(&b)) => value(b),
                (None, None) => model.zero_pose()[d],
            },
        })
        .collect()
}

/// The values of a numpy array field with the given shape.
fn array(person: &Value, key: &str, shape: &[usize]) -> Result<Vec<f64>, String> {
    match person.get(key) {
        Some(Value::Array { shape: s, data }) if s == shape => Ok(data.clone()),
        Some(Value::Array { shape: s, .. }) => {
            Err(format!("expected an array of shape {shape:?}, found {s:?}"))
        }
        Some(other) => Err(format!("expected a numpy array, found {}", other.kind())),
        None => Err("missing".into()),
    }
}

/// Adds or subtracts 2π so that consecutive values never jump by more than π.
fn unwrap(mut v: Vec<f64>) -> Vec<f64> {
    for i in 1..v.len() {
        let d = v[i] - v[i - 1];
        v[i] -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
    }
    v
}

/// Zero-phase Gaussian smoothing with σ in samples; edges reuse the end values.
pub fn gaussian(v: &[f64], sigma: f64) -> Vec<f64> {
    if sigma <= 0.0 || v.len() < 2 {
        return v.to_vec();
    }
    let r = (3.0 * sigma).ceil() as isize;
    let w: Vec<f64> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f64 = w.iter().sum();
    (0..v.len() as isize)
        .map(|i| {
            (-r..=r)
                .map(|o| v[(i + o).clamp(0, v.len() as isize - 1) as usize] * w[(o + r) as usize])
                .sum::<f64>()
                / total
        })
        .collect()
}

/// SMPL canonical axes (x left, y up, z forward) to ours (x forward, y left, z up).
fn to_ours() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
}

fn rot(aa: &[f64]) -> Matrix3<f64> {
    let d = to_ours();
    let v = d * Vector3::new(aa[0], aa[1], aa[2]);
    *Rotation3::from_scaled_axis(v).matrix()
}

/// Where each of our DoFs comes from, and the groups to decompose into.
struct Mapping<'a> {
    model: &'a Model,
    /// 0 body, 1 right hand, 2 left hand: whose detection a DoF depends on.
    part: Vec<usize>,
}

impl<'a> Mapping<'a> {
    fn new(model: &'a Model) -> Self {
        let part = model
            .dofs()
            .iter()
            .map(|d| {
                let hand =
                    d.class.region() == crate::model::Region::Hand && !d.name.contains("wrist");
                match (hand, d.name.starts_with("left_")) {
                    (false, _) => 0,
                    (true, false) => 1,
                    (true, true) => 2,
                }
            })
            .collect();
        Mapping { model, part }
    }

    fn group(&self, name: &str) -> Option<usize> {
        self.model.groups().iter().position(|g| g.name == name)
    }

    fn set_group(&self, name: &str, r: &Matrix3<f64>, q: &mut [f64]) {
        let Some(g) = self.group(name) else { return };
        let kin = &self.model.group_kinematics()[g];
        let target = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
        if let Ok(angles) = kin.decompose(&target) {
            for (&d, a) in kin.dofs().iter().zip(angles) {
                q[d] = a;
            }
        }
    }

    /// Splits the hand's orientation relative to the forearm over forearm roll, wrist
    /// flexion and deviation (only the wrist's two, on a body without forearm roll).
    fn set_forearm_and_wrist(&self, side: &str, r: &Matrix3<f64>, q: &mut [f64]) {
        let chain: Vec<usize> = ["forearm_roll", "wrist_flexion", "wrist_deviation"]
            .iter()
            .filter_map(|j| self.model.dof(&format!("{side}_{j}_joint")).ok())
            .collect();
        if chain.len() < 3 {
            self.set_group(&format!("{side}_wrist"), r, q);
            return;
        }
        let kin = self
            .model
            .chain_kinematics(&format!("{side}_forearm"), &chain);
        let target = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
        if let Ok(angles) = kin.decompose(&target) {
            for (&d, a) in kin.dofs().iter().zip(angles) {
                q[d] = a;
            }
        }
    }

    /// Body joints from the 72 SMPL pose values.
    fn body(&self, pose: &[f64], q: &mut [f64]) {
        let j = |i: usize| rot(&pose[3 * i..3 * i + 3]);
        self.set_group("chest", &(j(3) * j(6) * j(9)), q);
        self.set_group("neck", &(j(12) * j(15)), q);
        // (side, collar, shoulder, elbow, wrist, T-pose arm direction in our axes)
        for (side, collar, shoulder, elbow, wrist, dir) in [
            ("right", 14, 17, 19, 21, -1.0),
            ("left", 13, 16, 18, 20, 1.0),
        ] {
            let arm_t = Vector3::new(0.0, dir, 0.0);
            // Our rest frame of the arm (hanging, palm in, thumb forward) → SMPL's T-pose frame.
            let offset =
                *Rotation3::from_axis_angle(&Vector3::x_axis(), dir * std::f64::consts::FRAC_PI_2)
                    .matrix();
            let upper = j(collar) * j(shoulder);
            let fore = upper * j(elbow);
            let hand = fore * j(wrist) * offset;
            let u = upper * arm_t;
            let f = fore * arm_t;
            let bend = u.angle(&f);
            // The elbow's axis: perpendicular to the bend; SMPL's own twist when straight.
            let cross = u.cross(&f);
            let e = if cross.norm() > 1e-3 {
                cross.normalize()
            } else {
                let e0 = upper * offset * Vector3::new(0.0, -1.0, 0.0);
                (e0 - u * e0.dot(&u)).normalize()
            };
            // Our shoulder maps −Z (the hanging arm) to u and −Y (the elbow axis) to e.
            let z = -u.normalize();
            let y = -e;
            let x = y.cross(&z);
            let r_sh = Matrix3::from_columns(&[x, y, z]);
            self.set_group(&format!("{side}_shoulder"), &r_sh, q);
            if let Ok(d) = self.model.dof(&format!("{side}_elbow_joint")) {
                q[d] = bend;
            }
            // What forearm roll and wrist must add: the hand orientation relative to our
            // forearm (SMPL's elbow twist included).
            let r_fore = r_sh * Rotation3::from_axis_angle(&-Vector3::y_axis(), bend).matrix();
            let w = r_fore.transpose() * hand;
            self.set_forearm_and_wrist(side, &w, q);
        }
    }

    /// Finger joints of one hand (0 right, 1 left) from its 45 MANO values.
    fn hand(&self, side: usize, pose: &[f64], q: &mut [f64]) {
        let name = ["right", "left"][side];
        // Sign of flexion about SMPL's z for this side; abduction and thumb axes follow.
        let s = if side == 0 { 1.0 } else { -1.0 };
        let set = |q: &mut [f64], joint: &str, v: f64| {
            if let Ok(d) = self.model.dof(&format!("{name}_{joint}_joint")) {
                q[d] = v;
            }
        };
        let (mean, thumb_mean) = MEAN_HAND;
        // FrankMocap's order: index, middle, pinky, ring, thumb; three joints each.
        for (slot, finger) in ["index", "middle", "little", "ring"].iter().enumerate() {
            let toward_thumb = if matches!(*finger, "index" | "middle") {
                1.0
            } else {
                -1.0
            };
            for (k, part) in ["prox", "inter", "dist"].iter().enumerate() {
                let v = &pose[(slot * 3 + k) * 3..(slot * 3 + k) * 3 + 3];
                set(q, &format!("{finger}_{part}"), s * v[2] + mean[k + 1]);
                if k == 0 {
                    set(
                        q,
                        &format!("{finger}_abduction"),
                        s * toward_thumb * v[1] + mean[0],
                    );
                }
            }
        }
        let axis = Vector3::new(1.0, 0.0, s).normalize();
        for (k, part) in ["prox", "inter", "dist"].iter().enumerate() {
            let v = Vector3::from_column_slice(&pose[(12 + k) * 3..(12 + k) * 3 + 3]);
            set(
                q,
                &format!("thumb_{part}"),
                v.dot(&axis) + thumb_mean[k + 1],
            );
            if k == 0 {
                set(q, "thumb_opposition", v.x + thumb_mean[0]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose_with(joints: &[(usize, [f64; 3])]) -> Vec<f64> {
        let mut p = vec![0.0; 72];
        for (j, aa) in joints {
            p[3 * j..3 * j + 3].copy_from_slice(aa);
        }
        p
    }

    #[test]
    fn hanging_arms_are_our_rest_and_the_t_pose_is_abduction() {
        let m = std::sync::Arc::new(Model::signbot());
        let map = Mapping::new(&m);
        let half = std::f64::consts::FRAC_PI_2;
        // SMPL right arm down: rotate −x about +z by 90°; left arm: +x about −z.
        let mut q = m.zero_pose();
        map.body(
            &pose_with(&[
                (17, [0.0, 0.0, half]),
                (16, [0.0, 0.0, -half]),
                (19, [0.0, 1.0, 0.0]),
                (18, [0.0, -1.0, 0.0]),
            ]),
            &mut q,
        );
        for side in ["right", "left"] {
            for j in [
                "shoulder_flexion",
                "shoulder_abduction",
                "shoulder_rotation",
                "wrist_flexion",
            ] {
                let v = q[m.dof(&format!("{side}_{j}_joint")).unwrap()];
                assert!(v.abs() < 1e-9, "{side} {j} = {v}");
            }
            let e = q[m.dof(&format!("{side}_elbow_joint")).unwrap()];
            assert!((e - 1.0).abs() < 1e-9, "{side} elbow {e}");
        }
        // T-pose: arms straight out to the sides.
        let mut q = m.zero_pose();
        map.body(&vec![0.0; 72], &mut q);
        let poses = m.link_poses(&q);
        let r = poses[m.link("right_hand_link").unwrap()].translation.vector;
        let s = poses[m.link("right_shoulder_flexion_link").unwrap()]
            .translation
            .vector;
        assert!(
            (r.z - s.z).abs() < 0.02 && r.y < s.y - 0.45,
            "right hand out to the side: {r:?}"
        );
    }

    #[test]
    fn arm_and_hand_directions_are_reproduced() {
        use std::f64::consts::FRAC_PI_2;
        let m = std::sync::Arc::new(Model::signbot());
        let map = Mapping::new(&m);
        // A few right-arm poses (shoulder, elbow axis-angles in SMPL's frame) whose result
        // stays inside our joint limits.
        for (shoulder, elbow) in [
            ([0.3, 0.4, 1.2], [0.0, 0.9, 0.0]),
            ([-0.2, 0.8, 0.9], [0.1, 1.4, 0.0]),
            ([0.0, 1.1, 0.6], [0.0, 0.5, 0.2]),
        ] {
            let pose = pose_with(&[(17, shoulder), (19, elbow)]);
            let mut q = m.zero_pose();
            map.body(&pose, &mut q);
            for d in m.dofs() {
                let v = q[m.dof(&d.name).unwrap()];
                assert!(
                    v >= d.lower - 1e-9 && v <= d.upper + 1e-9,
                    "{} = {v} outside its limits",
                    d.name
                );
            }
            let arm_t = Vector3::new(0.0, -1.0, 0.0);
            let upper = rot(&pose[14 * 3..14 * 3 + 3]) * rot(&shoulder);
            let u = upper * arm_t;
            let f = upper * rot(&elbow) * arm_t;
            let poses = m.link_poses(&q);
            let at = |n: &str| poses[m.link(n).unwrap()].translation.vector;
            let ou = (at("right_forearm_link") - at("right_upper_arm_link")).normalize();
            let of = (at("right_hand_link") - at("right_forearm_link")).normalize();
            assert!((ou - u).norm() < 1e-6, "upper arm {ou:?} vs {u:?}");
            assert!((of - f).norm() < 1e-6, "forearm {of:?} vs {f:?}");
            // With forearm roll the hand's orientation is reproduced too (SMPL's elbow twist
            // lands on the roll), not only the arm's directions.
            let offset = Rotation3::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2);
            let hand = upper * rot(&elbow) * offset.matrix();
            let ours = poses[m.link("right_hand_link").unwrap()].rotation;
            let err = (ours.to_rotation_matrix().matrix() - hand).norm();
            assert!(err < 1e-6, "hand orientation off by {err}");
        }
    }

    #[test]
    fn finger_flexion_and_spread_land_on_their_joints() {
        let m = std::sync::Arc::new(Model::signbot());
        let map = Mapping::new(&m);
        let mut pose = vec![0.0; 45];
        pose[2] = 0.8; // right index MCP, about +z
        pose[(2 * 3) * 3 + 1] = -0.2; // right pinky MCP about y: spread away from the middle
        let mut q = m.zero_pose();
        map.hand(0, &pose, &mut q);
        let v = |n: &str| q[m.dof(n).unwrap()];
        assert!((v("right_index_prox_joint") - (0.8 + MEAN_HAND.0[1])).abs() < 1e-12);
        assert!((v("right_little_abduction_joint") - 0.2).abs() < 1e-12);
        assert!(
            (v("right_middle_inter_joint") - MEAN_HAND.0[2]).abs() < 1e-12,
            "zero pose is the mean hand"
        );
        // The same curl on the left hand is about −z.
        let mut left = vec![0.0; 45];
        left[2] = -0.8;
        let mut q = m.zero_pose();
        map.hand(1, &left, &mut q);
        let d = m.dof("left_index_prox_joint").unwrap();
        assert!((q[d] - (0.8 + MEAN_HAND.0[1])).abs() < 1e-12);
    }

    #[test]
    fn smoothing_keeps_constants_and_damps_jitter() {
        assert_eq!(gaussian(&[2.0; 9], 1.0), vec![2.0; 9]);
        let jitter: Vec<f64> = (0..20)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let s = gaussian(&jitter, 1.0);
        assert!(s[5..15].iter().all(|v| v.abs() < 0.2), "{s:?}");
        let u = unwrap(vec![3.0, -3.1, 3.05]);
        assert!(
            (u[1] - (-3.1 + std::f64::consts::TAU)).abs() < 1e-12 && (u[2] - 3.05).abs() < 1e-12
        );
    }
}
