//! Import of DeepMimic motion files: the 44-value body format and the paper authors'
//! 76-value whole-body format (body plus wrists and fingers).
//!
//! DeepMimic's frame is Y up, the character facing +X with +Z on its right; quaternions are
//! w first and give each joint's rotation relative to its parent, all frames aligned in the
//! rest pose (arms hanging). Ours is Z up, X forward, Y left, so a DeepMimic vector
//! (x, y, z) is our (x, −z, y). The root (position and rotation) and the legs are dropped:
//! our signer stands fixed. Each 3-DoF quaternion is split into the model's three revolutes,
//! picking per frame the equivalent angle set nearest the previous frame, so angles never
//! jump by 2π. Values outside the model's joint limits are clamped and counted.
//!
//! Whole-body specifics (the authors' `whole_upper_humanoid.urdf`): the wrist value is
//! flexion; the right wrist and all fingers flex for positive values, but the left wrist
//! turns the other way, so its sign is flipped. Finger values map one to one onto our
//! prox/inter/dist flexions (their pinkie is our little finger); our extra joints (wrist
//! deviation, finger abduction, thumb opposition) stay at zero.

use super::{Clip, LoopMode, MotionError};
use crate::model::Model;
use nalgebra::{Quaternion, UnitQuaternion};
use serde::Deserialize;
use std::f64::consts::PI;
use std::path::Path;

/// Columns of the body format.
pub const BODY_COLUMNS: usize = 44;
/// Columns of the authors' whole-body format.
pub const WHOLE_BODY_COLUMNS: usize = 76;

const FINGERS: [(&str, &str); 5] = [
    ("thumb", "thumb"),
    ("index", "index"),
    ("middle", "middle"),
    ("ring", "ring"),
    ("pinkie", "little"),
];
const PHALANGES: [&str; 3] = ["prox", "inter", "dist"];

/// What a column range of a DeepMimic frame holds.
#[derive(Clone, Debug)]
enum Field {
    Dt,
    Ignored(&'static str, usize),
    Quat(&'static str, &'static str),
    Scalar(String, String, f64),
}

impl Field {
    fn width(&self) -> usize {
        match self {
            Field::Dt | Field::Scalar(..) => 1,
            Field::Ignored(_, w) => *w,
            Field::Quat(..) => 4,
        }
    }
}

fn layout(columns: usize) -> Vec<Field> {
    use Field::*;
    let whole = columns == WHOLE_BODY_COLUMNS;
    let hand = |side: &'static str, short: &str, wrist_sign: f64| {
        let mut v = vec![Scalar(
            format!("{side}_wrist"),
            format!("{side}_wrist_flexion_joint"),
            wrist_sign,
        )];
        for (theirs, ours) in FINGERS {
            for p in PHALANGES {
                v.push(Scalar(
                    format!("{short}_{theirs}_{p}"),
                    format!("{side}_{ours}_{p}_joint"),
                    1.0,
                ));
            }
        }
        v
    };
    let mut f = vec![
        Dt,
        Ignored("root position", 3),
        Ignored("root rotation", 4),
        Quat("chest", "chest"),
        Quat("neck", "neck"),
        Ignored("right_hip", 4),
        Ignored("right_knee", 1),
        Ignored("right_ankle", 4),
        Quat("right_shoulder", "right_shoulder"),
        Scalar("right_elbow".into(), "right_elbow_joint".into(), 1.0),
    ];
    if whole {
        f.extend(hand("right", "r", 1.0));
    }
    f.extend([
        Ignored("left_hip", 4),
        Ignored("left_knee", 1),
        Ignored("left_ankle", 4),
        Quat("left_shoulder", "left_shoulder"),
        Scalar("left_elbow".into(), "left_elbow_joint".into(), 1.0),
    ]);
    if whole {
        f.extend(hand("left", "l", -1.0));
    }
    debug_assert_eq!(f.iter().map(Field::width).sum::<usize>(), columns);
    f
}

/// Joints clamped into their limits during an import.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportReport {
    /// Frames imported.
    pub frames: usize,
    /// Values per frame in the source (44 or 76).
    pub columns: usize,
    /// Per joint: how many frames were clamped and the largest excess (rad).
    pub clamped: Vec<(String, usize, f64)>,
}

#[derive(Deserialize)]
#[serde(rename_all = "PascalCase")]
struct DeepMimicFile {
    #[serde(rename = "Loop", default = "default_loop")]
    loop_mode: String,
    /// `None` where the file has null, or NaN/Infinity (which Python's json writes).
    frames: Vec<Vec<Option<f64>>>,
}

/// Replaces the bare tokens `NaN`, `Infinity` and `-Infinity` (not valid JSON, but written by
/// Python's json module) outside strings with `null`, so they can be reported by frame and
/// column instead of failing the whole parse.
fn nonfinite_to_null(text: &str) -> std::borrow::Cow<'_, str> {
    if !(text.contains("NaN") || text.contains("Infinity")) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut in_string = false;
    let mut escaped = false;
    let mut rest = text;
    while let Some(c) = rest.chars().next() {
        if in_string {
            out.push(c);
            match c {
                _ if escaped => escaped = false,
                '\\' => escaped = true,
                '"' => in_string = false,
                _ => {}
            }
            rest = &rest[c.len_utf8()..];
            continue;
        }
        if c == '"' {
            in_string = true;
        }
        let token = ["-Infinity", "Infinity", "NaN"]
            .into_iter()
            .find(|t| rest.starts_with(t));
        match token {
            Some(t) => {
                out.push_str("null");
                rest = &rest[t.len()..];
            }
            None => {
                out.push(c);
                rest = &rest[c.len_utf8()..];
            }
        }
    }
    std::borrow::Cow::Owned(out)
}

fn default_loop() -> String {
    "wrap".into()
}

/// Reads a DeepMimic file into a clip for `model`.
pub fn import_file(model: &Model, path: &Path) -> Result<(Clip, ImportReport), MotionError> {
    let text = std::fs::read_to_string(path).map_err(|source| MotionError::Io {
        path: path.to_owned(),
        source,
    })?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "clip".into());
    import_str(model, &text, &path.display().to_string(), &name)
}

/// Parses DeepMimic JSON into a clip for `model`; `origin` names the source in errors.
pub fn import_str(
    model: &Model,
    text: &str,
    origin: &str,
    name: &str,
) -> Result<(Clip, ImportReport), MotionError> {
    let file: DeepMimicFile =
        serde_json::from_str(&nonfinite_to_null(text)).map_err(|e| MotionError::Json {
            path: origin.into(),
            message: e.to_string(),
        })?;
    let bad = |place: String, problem: String| MotionError::Bad {
        path: origin.into(),
        place,
        problem,
    };
    let loop_mode = match file.loop_mode.as_str() {
        "wrap" => LoopMode::Wrap,
        "none" => LoopMode::None,
        other => {
            return Err(bad(
                "Loop".into(),
                format!("expected \"wrap\" or \"none\", found \"{other}\""),
            ))
        }
    };
    if file.frames.is_empty() {
        return Err(bad("Frames".into(), "the file has no frames".into()));
    }
    let columns = file.frames[0].len();
    // Every value must be a number: report the first gap by frame and column.
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(file.frames.len());
    for (fi, row) in file.frames.iter().enumerate() {
        let mut out = Vec::with_capacity(row.len());
        for (c, v) in row.iter().enumerate() {
            match v {
                Some(x) => out.push(*x),
                None => {
                    let place = if columns == BODY_COLUMNS || columns == WHOLE_BODY_COLUMNS {
                        format!(
                            "frame {fi}, column {c} ({})",
                            column_name(&layout(columns), c)
                        )
                    } else {
                        format!("frame {fi}, column {c}")
                    };
                    return Err(bad(place, "NaN, infinity or null is not a value".into()));
                }
            }
        }
        rows.push(out);
    }
    if columns != BODY_COLUMNS && columns != WHOLE_BODY_COLUMNS {
        return Err(bad(
            "frame 0".into(),
            format!(
                "has {columns} values; expected {BODY_COLUMNS} (DeepMimic body) or \
                 {WHOLE_BODY_COLUMNS} (whole body with hands)"
            ),
        ));
    }
    let fields = layout(columns);
    let dt = rows[0][0];
    if !(dt.is_finite() && dt > 0.0) {
        return Err(bad(
            "frame 0, column 0 (dt)".into(),
            format!("{dt} is not a frame duration"),
        ));
    }

    let groups: Vec<usize> = fields
        .iter()
        .filter_map(|f| match f {
            Field::Quat(_, g) => model.groups().iter().position(|x| x.name == *g),
            _ => None,
        })
        .collect();
    let n_quat = fields
        .iter()
        .filter(|f| matches!(f, Field::Quat(..)))
        .count();
    if groups.len() != n_quat {
        return Err(bad(
            "model".into(),
            format!(
                "model `{}` lacks the chest, neck or shoulder joints",
                model.name
            ),
        ));
    }
    let mut frames = Vec::with_capacity(rows.len());
    let mut prev: Option<Vec<f64>> = None;
    let n_rows = rows.len();
    for (fi, row) in rows.iter().enumerate() {
        if row.len() != columns {
            return Err(bad(
                format!("frame {fi}"),
                format!("has {} values; frame 0 has {columns}", row.len()),
            ));
        }
        if let Some(c) = row.iter().position(|v| !v.is_finite()) {
            return Err(bad(
                format!("frame {fi}, column {c} ({})", column_name(&fields, c)),
                format!("{} is not a finite number", row[c]),
            ));
        }
        // The last frame's duration is unused (DeepMimic often writes 0 there).
        if fi + 1 < n_rows && (row[0] - dt).abs() > 1e-3 * dt {
            return Err(bad(
                format!("frame {fi}, column 0 (dt)"),
                format!("frame duration {} differs from the first frame's {dt}; only constant frame rates are supported", row[0]),
            ));
        }
        let mut q = model.zero_pose();
        let mut c = 0;
        let mut g = 0;
        for field in &fields {
            match field {
                Field::Dt | Field::Ignored(..) => {}
                Field::Quat(label, _) => {
                    let v = &row[c..c + 4];
                    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if (norm - 1.0).abs() > 1e-3 {
                        return Err(bad(
                            format!("frame {fi}, columns {c}..{} ({label})", c + 3),
                            format!("quaternion has norm {norm:.4}, expected 1"),
                        ));
                    }
                    // DeepMimic (x, y, z) is our (x, −z, y).
                    let r = UnitQuaternion::new_normalize(Quaternion::new(v[0], v[1], -v[3], v[2]));
                    let kin = &model.group_kinematics()[groups[g]];
                    let angles = kin
                        .decompose(&r)
                        .map_err(|e| bad(format!("frame {fi} ({label})"), e.to_string()))?;
                    let dofs = kin.dofs();
                    let chosen = choose_branch(&angles, dofs, prev.as_deref(), model);
                    for (&d, a) in dofs.iter().zip(chosen) {
                        q[d] = a;
                    }
                    g += 1;
                }
                Field::Scalar(_, joint, sign) => {
                    let d = model
                        .dof(joint)
                        .map_err(|e| bad(format!("frame {fi}"), e.to_string()))?;
                    q[d] = sign * row[c];
                }
            }
            c += field.width();
        }
        prev = Some(q.clone());
        frames.push(q);
    }

    let mut report = ImportReport {
        frames: frames.len(),
        columns,
        clamped: Vec::new(),
    };
    for (d, dof) in model.dofs().iter().enumerate() {
        let mut count = 0;
        let mut worst: f64 = 0.0;
        for f in &mut frames {
            let c = dof.clamp(f[d]);
            if c != f[d] {
                count += 1;
                worst = worst.max((c - f[d]).abs());
                f[d] = c;
            }
        }
        if count > 0 {
            report.clamped.push((dof.name.clone(), count, worst));
        }
    }
    let clip = Clip::new(
        name,
        1.0 / dt,
        loop_mode,
        model.dof_names(),
        frames,
        &format!("deepmimic {columns}-value file {origin}"),
    )?;
    Ok((clip, report))
}

fn column_name(fields: &[Field], column: usize) -> String {
    let mut c = 0;
    for f in fields {
        if column < c + f.width() {
            return match f {
                Field::Dt => "dt".into(),
                Field::Ignored(l, _) | Field::Quat(l, _) => (*l).into(),
                Field::Scalar(l, _, _) => l.clone(),
            };
        }
        c += f.width();
    }
    "?".into()
}

/// Of the two angle triples that give the same rotation, (a, b, c) and (a+π, π−b, c+π), the
/// one nearest the previous frame (after unwrapping by 2π), or on the first frame the one
/// that needs less clamping.
fn choose_branch(angles: &[f64], dofs: &[usize], prev: Option<&[f64]>, model: &Model) -> Vec<f64> {
    let mut candidates = vec![angles.to_vec()];
    if angles.len() == 3 {
        candidates.push(vec![angles[0] + PI, PI - angles[1], angles[2] + PI]);
    }
    let score = |cand: &mut Vec<f64>| -> f64 {
        match prev {
            Some(p) => {
                let mut dist = 0.0;
                for (a, &d) in cand.iter_mut().zip(dofs) {
                    *a = unwrap_near(*a, p[d]);
                    dist += (*a - p[d]).powi(2);
                }
                dist
            }
            None => {
                for a in cand.iter_mut() {
                    *a = unwrap_near(*a, 0.0);
                }
                cand.iter()
                    .zip(dofs)
                    .map(|(a, &d)| (model.dofs()[d].clamp(*a) - a).powi(2) + 1e-6 * a * a)
                    .sum()
            }
        }
    };
    let mut best = None;
    for mut c in candidates {
        let s = score(&mut c);
        if best.as_ref().is_none_or(|(bs, _)| s < *bs) {
            best = Some((s, c));
        }
    }
    best.expect("one candidate").1
}

fn unwrap_near(a: f64, reference: f64) -> f64 {
    a + (2.0 * PI) * ((reference - a) / (2.0 * PI)).round()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity_frame(columns: usize) -> Vec<f64> {
        let mut f = vec![0.0; columns];
        f[0] = 1.0 / 30.0;
        f[2] = 0.9;
        for field_start in quat_columns(columns) {
            f[field_start] = 1.0;
        }
        f[4] = 1.0;
        for c in [16, 21] {
            f[c] = 1.0;
        }
        let (lh, la) = if columns == WHOLE_BODY_COLUMNS {
            (46, 51)
        } else {
            (30, 35)
        };
        f[lh] = 1.0;
        f[la] = 1.0;
        f
    }

    fn quat_columns(columns: usize) -> Vec<usize> {
        let fields = layout(columns);
        let mut c = 0;
        let mut out = vec![];
        for f in &fields {
            if matches!(f, Field::Quat(..)) {
                out.push(c);
            }
            c += f.width();
        }
        out
    }

    fn file(frames: &[Vec<f64>]) -> String {
        serde_json::json!({"Loop": "wrap", "Frames": frames}).to_string()
    }

    #[test]
    fn shoulder_quaternion_lands_on_the_right_revolutes() {
        let m = Model::signbot();
        // Right shoulder raised forward 60°: DeepMimic rotates about +Z (its right) to swing
        // the arm from -Y (down) toward +X (forward).
        let mut f = identity_frame(BODY_COLUMNS);
        let h = (PI / 6.0).sin();
        f[25..29].copy_from_slice(&[(PI / 6.0).cos(), 0.0, 0.0, h]);
        f[29] = 0.5;
        let (clip, report) = import_str(&m, &file(&[f]), "t", "t").unwrap();
        assert!(report.clamped.is_empty(), "{report:?}");
        let q = &clip.frames[0];
        let flex = q[m.dof("right_shoulder_flexion_joint").unwrap()];
        assert!((flex - PI / 3.0).abs() < 1e-9, "flexion {flex}");
        assert!(q[m.dof("right_shoulder_abduction_joint").unwrap()].abs() < 1e-9);
        assert_eq!(q[m.dof("right_elbow_joint").unwrap()], 0.5);
        // Forward kinematics agrees: the hand moved forward.
        let poses = m.link_poses(q);
        assert!(poses[m.link("right_hand_link").unwrap()].translation.x > 0.3);
    }

    #[test]
    fn whole_body_maps_wrists_and_fingers() {
        let m = Model::signbot();
        let mut f = identity_frame(WHOLE_BODY_COLUMNS);
        f[30] = 0.4; // right wrist
        f[31 + 3 * 4 + 1] = 0.9; // r_pinkie_inter
        f[60] = 0.3; // left wrist
        f[61] = 0.2; // l_thumb_prox
        let (clip, _) = import_str(&m, &file(&[f.clone(), f]), "t", "t").unwrap();
        let q = &clip.frames[1];
        assert_eq!(q[m.dof("right_wrist_flexion_joint").unwrap()], 0.4);
        assert_eq!(q[m.dof("left_wrist_flexion_joint").unwrap()], -0.3);
        assert_eq!(q[m.dof("right_little_inter_joint").unwrap()], 0.9);
        assert_eq!(q[m.dof("left_thumb_prox_joint").unwrap()], 0.2);
        assert_eq!(clip.loop_mode, LoopMode::Wrap);
        assert!((clip.fps - 30.0).abs() < 1e-9);
    }

    #[test]
    fn angles_stay_continuous_through_large_rotations() {
        let m = Model::signbot();
        // Neck turning steadily about the vertical through ±180°.
        let frames: Vec<Vec<f64>> = (0..40)
            .map(|i| {
                let a = -1.2 + 0.06 * i as f64;
                let mut f = identity_frame(BODY_COLUMNS);
                f[12..16].copy_from_slice(&[(a / 2.0).cos(), 0.0, (a / 2.0).sin(), 0.0]);
                f
            })
            .collect();
        let (clip, _) = import_str(&m, &file(&frames), "t", "t").unwrap();
        let d = m.dof("neck_yaw_joint").unwrap();
        for w in clip.frames.windows(2) {
            assert!(
                (w[1][d] - w[0][d]).abs() < 0.1,
                "jump {} -> {}",
                w[0][d],
                w[1][d]
            );
        }
    }

    #[test]
    fn errors_name_frame_and_column() {
        let m = Model::signbot();
        let good = identity_frame(BODY_COLUMNS);
        let mut short = good.clone();
        short.pop();
        let e = import_str(&m, &file(&[good.clone(), short]), "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("w.txt: frame 1"), "{e}");
        let mut q = good.clone();
        q[8] = 0.5;
        let e = import_str(&m, &file(&[good.clone(), q]), "w.txt", "w").unwrap_err();
        assert!(
            e.to_string().contains("frame 1, columns 8..11 (chest)"),
            "{e}"
        );
        assert!(e.to_string().contains("norm"), "{e}");
        let e = import_str(&m, &file(&[vec![0.0; 10]]), "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("44"), "{e}");
        let e = import_str(&m, "{\"Loop\": \"wrap\", \"Frames\": []}", "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("no frames"), "{e}");
        let e = import_str(&m, "{\"Frames\": [[1, 2,]]}", "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        // NaN cannot be written in JSON, but a huge number overflows to infinity.
        let text = file(std::slice::from_ref(&good)).replacen("0.9", "1e999", 1);
        let e = import_str(&m, &text, "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("w.txt"), "{e}");
    }
}
