//! Import of DeepMimic motion files: the 44-value body format and the paper authors'
//! 76-value whole-body format (body plus wrists and fingers).
//!
//! DeepMimic's frame is Y up, the character facing +X with +Z on its right; quaternions are
//! w first and give each joint's rotation relative to its parent, all frames aligned in the
//! rest pose (arms hanging). Ours is Z up, X forward, Y left, so a DeepMimic vector
//! (x, y, z) is our (x, −z, y). The root (position and rotation) and the legs are dropped:
//! our signer stands fixed.
//!
//! Quaternions are normalised, as DeepMimic does (its own clips have norms from 0.8 to 1.12);
//! one whose norm is off by more than 0.5 is refused as broken. Each frame's first value is
//! its duration (the last frame's is unused); where durations vary, the clip is resampled at
//! the median duration.
//!
//! Each 3-DoF quaternion is split into the model's three revolutes. A rotation has two Euler
//! solutions, (a, b, c) and (a + π, π − b, c + π), each angle also shifted by any multiple of
//! 2π; the limits rarely admit more than one, and for some poses none (the model's shoulder
//! twist spans ±1.6 rad where a dancer's arm overhead needs about π). Per joint the importer
//! picks one candidate per frame minimising, over the whole clip,
//! `Σ_frames W·dt·|excess|² + Σ_steps |Δ|²`: the excess over the limits, and the step between
//! consecutive frames' clamped angles (including last → first for a looping clip), with
//! W = 100 /s. Where an in-limit, continuous path exists it costs next to nothing and is
//! taken. Where they conflict, a switch to another solution is a jump (about π in two angles,
//! |Δ|² ≈ 20) that the clip interpolates through wrong poses and differentiates into a
//! velocity spike, and the servos take a while to cross: so a brief or small excursion past a
//! limit is clamped, and only a long or large one (1 rad beyond for 0.2 s) switches. W was
//! chosen on pybullet's clips as the value at which the retargeted robot scores best against
//! the source motion. Values outside the limits are then clamped and counted. A remaining
//! jump (angles changing π/2 more than the source rotation does) is counted and spread
//! linearly over about 0.1 s around it, so the reference stays trackable: on pybullet's
//! arms-overhead clips that raised both the retargeting score and the score against the
//! source.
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
use std::f64::consts::{FRAC_PI_2, PI, TAU};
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

/// What an import changed or found: clamped joints, normalised quaternions, resampling and
/// jumps between equivalent joint angles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportReport {
    /// Frames imported.
    pub frames: usize,
    /// Values per frame in the source (44 or 76).
    pub columns: usize,
    /// Per joint: how many frames were clamped and the largest excess (rad).
    pub clamped: Vec<(String, usize, f64)>,
    /// Quaternions of the joints used whose norm differed from 1 by more than rounding
    /// (1e-6); all are normalised, as DeepMimic does.
    pub normalised: usize,
    /// The largest |norm − 1| of those quaternions.
    pub max_norm_error: f64,
    /// Frames in the source; differs from `frames` where the clip was resampled.
    pub source_frames: usize,
    /// Shortest and longest source frame duration (s) where they differ and the clip was
    /// resampled to a constant rate.
    pub resampled: Option<(f64, f64)>,
    /// Per 3-DoF joint: steps between frames (the seam included for a looping clip) where an
    /// angle changes by π/2 more than the source's rotation does: a switch to another
    /// equivalent solution that the joint limits forced. Each is spread over about 0.1 s.
    pub jumps: Vec<(String, usize)>,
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
    let text = crate::file::read_text(path)?;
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
    let file: DeepMimicFile = crate::file::parse_json(&nonfinite_to_null(text), origin)?;
    let loop_mode = parse_loop_mode(&file.loop_mode, origin)?;
    if file.frames.is_empty() {
        return Err(bad(
            origin,
            "Frames".into(),
            "the file has no frames".into(),
        ));
    }
    let columns = file.frames[0].len();
    let mut rows = numeric_rows(&file.frames, columns, origin)?;
    let fields = checked_layout(&rows, columns, origin)?;
    let groups = quat_groups(model, &fields, origin)?;

    let mut report = ImportReport {
        columns,
        source_frames: rows.len(),
        ..ImportReport::default()
    };
    normalise_quaternions(&mut rows, &fields, &mut report)
        .map_err(|(place, p)| bad(origin, place, p))?;
    let (rows, dt) = constant_rate(rows, &fields, &mut report, origin)?;
    let split = decompose_rows(model, &rows, &fields, &groups, origin)?;
    let wrap = loop_mode == LoopMode::Wrap;
    let (mut frames, ramps) = choose_solutions(model, &groups, split, dt, wrap, &mut report);
    report.frames = frames.len();
    clamp_to_limits(model, &mut frames, &mut report);
    let half = (RAMP_HALF_WIDTH / dt).round() as usize;
    for (dofs, jumps) in ramps {
        for f in jumps {
            ramp(&mut frames, dofs, f, half, wrap);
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

/// An unusable value in `origin` at `place`.
fn bad(origin: &str, place: String, problem: String) -> MotionError {
    MotionError::Bad {
        path: origin.into(),
        place,
        problem,
    }
}

/// The file's `Loop` field as a loop mode.
fn parse_loop_mode(loop_mode: &str, origin: &str) -> Result<LoopMode, MotionError> {
    match loop_mode {
        "wrap" => Ok(LoopMode::Wrap),
        "none" => Ok(LoopMode::None),
        other => Err(bad(
            origin,
            "Loop".into(),
            format!("expected \"wrap\" or \"none\", found \"{other}\""),
        )),
    }
}

/// The frames as plain numbers; the first null, NaN or infinity is an error naming its place.
fn numeric_rows(
    frames: &[Vec<Option<f64>>],
    columns: usize,
    origin: &str,
) -> Result<Vec<Vec<f64>>, MotionError> {
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(frames.len());
    for (fi, row) in frames.iter().enumerate() {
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
                    let problem = "NaN, infinity or null is not a value".into();
                    return Err(bad(origin, place, problem));
                }
            }
        }
        rows.push(out);
    }
    Ok(rows)
}

/// The layout for `columns` values, once every row is checked against it.
fn checked_layout(
    rows: &[Vec<f64>],
    columns: usize,
    origin: &str,
) -> Result<Vec<Field>, MotionError> {
    if columns != BODY_COLUMNS && columns != WHOLE_BODY_COLUMNS {
        return Err(bad(
            origin,
            "frame 0".into(),
            format!(
                "has {columns} values; expected {BODY_COLUMNS} (DeepMimic humanoid) or \
                 {WHOLE_BODY_COLUMNS} (humanoid with hands): not a humanoid motion"
            ),
        ));
    }
    let fields = layout(columns);
    let n_rows = rows.len();
    for (fi, row) in rows.iter().enumerate() {
        if row.len() != columns {
            return Err(bad(
                origin,
                format!("frame {fi}"),
                format!("has {} values; frame 0 has {columns}", row.len()),
            ));
        }
        if let Some(c) = row.iter().position(|v| !v.is_finite()) {
            return Err(bad(
                origin,
                format!("frame {fi}, column {c} ({})", column_name(&fields, c)),
                format!("{} is not a finite number", row[c]),
            ));
        }
        // The last frame's duration is unused (DeepMimic often writes 0 there).
        if (fi == 0 || fi + 1 < n_rows) && row[0] <= 0.0 {
            return Err(bad(
                origin,
                format!("frame {fi}, column 0 (dt)"),
                format!("{} is not a frame duration", row[0]),
            ));
        }
    }
    Ok(fields)
}

/// The model's joint group for each quaternion field, in field order.
fn quat_groups(model: &Model, fields: &[Field], origin: &str) -> Result<Vec<usize>, MotionError> {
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
            origin,
            "model".into(),
            format!(
                "model `{}` lacks the chest, neck or shoulder joints",
                model.name
            ),
        ));
    }
    Ok(groups)
}

/// The rows at one frame duration (resampled at the median where durations vary), and it.
fn constant_rate(
    rows: Vec<Vec<f64>>,
    fields: &[Field],
    report: &mut ImportReport,
    origin: &str,
) -> Result<(Vec<Vec<f64>>, f64), MotionError> {
    let n_rows = rows.len();
    match frame_duration(&rows) {
        Ok(dt) => Ok((rows, dt)),
        Err((dt, shortest, longest)) => {
            let starts: Vec<f64> = rows
                .iter()
                .scan(0.0, |t, r| {
                    let start = *t;
                    *t += r[0];
                    Some(start)
                })
                .collect();
            let n = (starts[n_rows - 1] / dt + 1e-6).floor() as usize + 1;
            if n > 10 * n_rows {
                let fi = rows.iter().position(|r| r[0] == longest).unwrap_or(0);
                return Err(bad(
                    origin,
                    format!("frame {fi}, column 0 (dt)"),
                    format!(
                        "frame duration {longest} is too long beside the typical {dt}: \
                         resampling would make {n} frames of {n_rows}"
                    ),
                ));
            }
            let out = resample(&rows, &starts, fields, dt, n);
            report.resampled = Some((shortest, longest));
            Ok((out, dt))
        }
    }
}

/// Model frames holding the scalars, and per quaternion group its angle sets and rotations.
struct Decomposed {
    frames: Vec<Vec<f64>>,
    candidates: Vec<Vec<Vec<Candidate>>>,
    rotations: Vec<Vec<UnitQuaternion<f64>>>,
}

/// Puts scalars straight into frames; turns each quaternion into its equivalent angle sets.
fn decompose_rows(
    model: &Model,
    rows: &[Vec<f64>],
    fields: &[Field],
    groups: &[usize],
    origin: &str,
) -> Result<Decomposed, MotionError> {
    let n_quat = groups.len();
    let mut frames = Vec::with_capacity(rows.len());
    let mut candidates: Vec<Vec<Vec<Candidate>>> = vec![Vec::with_capacity(rows.len()); n_quat];
    let mut rotations: Vec<Vec<UnitQuaternion<f64>>> = vec![Vec::with_capacity(rows.len()); n_quat];
    for (fi, row) in rows.iter().enumerate() {
        let mut q = model.zero_pose();
        let mut c = 0;
        let mut g = 0;
        for field in fields {
            match field {
                Field::Dt | Field::Ignored(..) => {}
                Field::Quat(label, _) => {
                    let v = &row[c..c + 4];
                    // DeepMimic (x, y, z) is our (x, −z, y).
                    let r = UnitQuaternion::new_normalize(Quaternion::new(v[0], v[1], -v[3], v[2]));
                    let kin = &model.group_kinematics()[groups[g]];
                    let angles = kin
                        .decompose(&r)
                        .map_err(|e| bad(origin, format!("frame {fi} ({label})"), e.to_string()))?;
                    let limits: Vec<(f64, f64)> = kin
                        .dofs()
                        .iter()
                        .map(|&d| (model.dofs()[d].lower, model.dofs()[d].upper))
                        .collect();
                    candidates[g].push(equivalents(&angles, &limits));
                    rotations[g].push(r);
                    g += 1;
                }
                Field::Scalar(_, joint, sign) => {
                    let d = model
                        .dof(joint)
                        .map_err(|e| bad(origin, format!("frame {fi}"), e.to_string()))?;
                    q[d] = sign * row[c];
                }
            }
            c += field.width();
        }
        frames.push(q);
    }
    Ok(Decomposed {
        frames,
        candidates,
        rotations,
    })
}

/// Per 3-DoF group left with jumps: its DoFs and the frames the jumps enter.
type Ramps<'m> = Vec<(&'m [usize], Vec<usize>)>;

/// Writes each group's chosen angles into the frames; returns them and the jumps to ramp.
fn choose_solutions<'m>(
    model: &'m Model,
    groups: &[usize],
    split: Decomposed,
    dt: f64,
    wrap: bool,
    report: &mut ImportReport,
) -> (Vec<Vec<f64>>, Ramps<'m>) {
    let Decomposed {
        mut frames,
        candidates,
        rotations,
    } = split;
    let mut ramps: Ramps = Vec::new();
    for (g, cands) in candidates.iter().enumerate() {
        let kin = &model.group_kinematics()[groups[g]];
        let path = choose_path(cands, dt, wrap);
        for (f, &k) in path.iter().enumerate() {
            for (&d, &a) in kin.dofs().iter().zip(&cands[f][k].angles) {
                frames[f][d] = a;
            }
        }
        let jumps = jumps_in_path(cands, &path, &rotations[g], wrap);
        if !jumps.is_empty() {
            report.jumps.push((kin.name().to_string(), jumps.len()));
            ramps.push((kin.dofs(), jumps));
        }
    }
    (frames, ramps)
}

/// The frames a jump of `path` enters (0: the loop seam); a solution switch, not motion.
fn jumps_in_path(
    cands: &[Vec<Candidate>],
    path: &[usize],
    rotations: &[UnitQuaternion<f64>],
    wrap: bool,
) -> Vec<usize> {
    let n = path.len();
    // The angles change far more than the source's rotation does, which a switch of solution
    // does and motion does not.
    (if wrap && n > 1 { 0 } else { 1 }..n)
        .filter(|&f| {
            let p = (f + n - 1) % n;
            let (a, b) = (&cands[p][path[p]].clamped, &cands[f][path[f]].clamped);
            let turn = rotations[p].angle_to(&rotations[f]);
            a.iter()
                .zip(b)
                .any(|(x, y)| (x - y).abs() > turn + FRAC_PI_2)
        })
        .collect()
}

/// Clamps every value into its joint's limits, reporting count and worst excess per joint.
fn clamp_to_limits(model: &Model, frames: &mut [Vec<f64>], report: &mut ImportReport) {
    for (d, dof) in model.dofs().iter().enumerate() {
        let mut count = 0;
        let mut worst: f64 = 0.0;
        for f in frames.iter_mut() {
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
}

/// Half the time (s) over which a jump between equivalent solutions is spread.
const RAMP_HALF_WIDTH: f64 = 0.05;

/// Spreads the jump into frame `f` of the `dofs` over `half` frames either side: the frames
/// between `f − half` and `f + half − 1` (around the seam for a looping clip) are replaced by
/// the straight line between those two, which stays within the limits when they are.
fn ramp(frames: &mut [Vec<f64>], dofs: &[usize], f: usize, half: usize, wrap: bool) {
    let n = frames.len();
    if half < 2 || 2 * half >= n {
        return;
    }
    let (start, len) = if wrap {
        ((f + n - half) % n, 2 * half - 1)
    } else {
        let start = f.saturating_sub(half);
        (start, (f + half - 1).min(n - 1) - start)
    };
    let end = (start + len) % n;
    for &d in dofs {
        let (a, b) = (frames[start][d], frames[end][d]);
        for i in 1..len {
            frames[(start + i) % n][d] = a + (b - a) * i as f64 / len as f64;
        }
    }
}

/// How far a quaternion's norm may be from 1 and still be normalised rather than refused: a
/// norm off by half is a broken value, not a rounding or authoring slip.
const MAX_NORM_ERROR: f64 = 0.5;
/// Norm errors up to this are print rounding, not counted as normalised.
const NORM_ROUNDING: f64 = 1e-6;

/// Normalises every quaternion the import uses, in place, counting those that were off.
/// Errors are (place, problem).
fn normalise_quaternions(
    rows: &mut [Vec<f64>],
    fields: &[Field],
    report: &mut ImportReport,
) -> Result<(), (String, String)> {
    for (fi, row) in rows.iter_mut().enumerate() {
        let mut c = 0;
        for field in fields {
            if let Field::Quat(label, _) = field {
                let v = &mut row[c..c + 4];
                let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                let error = (norm - 1.0).abs();
                if error > MAX_NORM_ERROR {
                    return Err((
                        format!("frame {fi}, columns {c}..{} ({label})", c + 3),
                        format!(
                            "quaternion has norm {norm:.4}; expected 1 (within {MAX_NORM_ERROR} \
                             it would be normalised)"
                        ),
                    ));
                }
                if error > NORM_ROUNDING {
                    report.normalised += 1;
                }
                report.max_norm_error = report.max_norm_error.max(error);
                v.iter_mut().for_each(|x| *x /= norm);
            }
            c += field.width();
        }
    }
    Ok(())
}

/// The file's frame duration if every frame but the last has it (within 0.1 %); otherwise
/// `Err((typical, shortest, longest))`, the typical being the median.
fn frame_duration(rows: &[Vec<f64>]) -> Result<f64, (f64, f64, f64)> {
    let first = rows[0][0];
    let timed = &rows[..rows.len().saturating_sub(1).max(1)];
    if timed.iter().all(|r| (r[0] - first).abs() <= 1e-3 * first) {
        return Ok(first);
    }
    let mut d: Vec<f64> = timed.iter().map(|r| r[0]).collect();
    d.sort_by(f64::total_cmp);
    Err((d[d.len() / 2], d[0], d[d.len() - 1]))
}

/// `n` rows at a constant frame duration `dt`, from rows whose durations (column 0) vary and
/// which start at `starts`: each multiple of `dt` is interpolated between the source frames
/// around it, quaternions along the shorter arc (normalised linear interpolation), other
/// values linearly.
fn resample(
    rows: &[Vec<f64>],
    starts: &[f64],
    fields: &[Field],
    dt: f64,
    n: usize,
) -> Vec<Vec<f64>> {
    let last = rows.len() - 1;
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    for k in 0..n {
        let t = k as f64 * dt;
        while i + 1 < last && starts[i + 1] <= t {
            i += 1;
        }
        let j = (i + 1).min(last);
        let (a, b) = (&rows[i], &rows[j]);
        let span = starts[j] - starts[i];
        let w = if span > 0.0 {
            ((t - starts[i]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut row: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + (y - x) * w).collect();
        row[0] = dt;
        let mut c = 0;
        for field in fields {
            if matches!(field, Field::Quat(..)) {
                let dot: f64 = (c..c + 4).map(|m| a[m] * b[m]).sum();
                let s = if dot < 0.0 { -1.0 } else { 1.0 };
                let v: Vec<f64> = (c..c + 4).map(|m| a[m] + (s * b[m] - a[m]) * w).collect();
                let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                for (m, x) in v.iter().enumerate() {
                    row[c + m] = x / norm;
                }
            }
            c += field.width();
        }
        out.push(row);
    }
    out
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

/// One way of writing a joint group's rotation as angles.
#[derive(Clone, Debug)]
struct Candidate {
    /// One angle per DoF of the group (rad).
    angles: Vec<f64>,
    /// The same, clamped into the limits: what the clip will hold.
    clamped: Vec<f64>,
    /// Sum of squared excesses over the limits (rad²).
    excess: f64,
}

/// Every angle set near the limits that gives the same rotation as `angles` (from
/// `decompose`): for three DoF both Euler branches, (a, b, c) and (a + π, π − b, c + π);
/// each angle shifted by every multiple of 2π that lands within π of its limits (further out,
/// another shift is always nearer the range).
fn equivalents(angles: &[f64], limits: &[(f64, f64)]) -> Vec<Candidate> {
    let mut branches = vec![angles.to_vec()];
    if angles.len() == 3 {
        branches.push(vec![angles[0] + PI, PI - angles[1], angles[2] + PI]);
    }
    let mut out = Vec::new();
    for branch in branches {
        let mut sets: Vec<Vec<f64>> = vec![vec![]];
        for (&x, &(lo, hi)) in branch.iter().zip(limits) {
            // A very wide range would allow many turns: keep three either side of zero.
            let (from, to) = if hi - lo > 4.0 * PI {
                let m = 0.0f64.clamp(lo, hi);
                (m - 3.0 * PI, m + 3.0 * PI)
            } else {
                (lo - PI, hi + PI)
            };
            let mut options = Vec::new();
            let mut k = ((from - x) / TAU).ceil();
            while x + k * TAU <= to {
                options.push(x + k * TAU);
                k += 1.0;
            }
            sets = sets
                .into_iter()
                .flat_map(|s| {
                    options.iter().map(move |&o| {
                        let mut s = s.clone();
                        s.push(o);
                        s
                    })
                })
                .collect();
        }
        for angles in sets {
            let clamped: Vec<f64> = angles
                .iter()
                .zip(limits)
                .map(|(a, &(lo, hi))| a.clamp(lo, hi))
                .collect();
            let excess = angles
                .iter()
                .zip(&clamped)
                .map(|(a, c)| (a - c).powi(2))
                .sum();
            out.push(Candidate {
                angles,
                clamped,
                excess,
            });
        }
    }
    out
}

/// Weight of clamping against continuity (1/s): a path pays `CLAMP_WEIGHT · dt · excess` per
/// frame and the squared step of the clamped angles between frames.
const CLAMP_WEIGHT: f64 = 100.0;

/// One candidate per frame: the path of least total cost (frames' clamping plus steps), by
/// dynamic programming; for a looping clip the step from the last frame to the first counts
/// too.
fn choose_path(cands: &[Vec<Candidate>], dt: f64, wrap: bool) -> Vec<usize> {
    let n = cands.len();
    // The tiny pull toward zero only breaks exact ties (a single frame, the singularity).
    let node = |c: &Candidate| {
        CLAMP_WEIGHT * dt * c.excess + 1e-9 * c.angles.iter().map(|a| a * a).sum::<f64>()
    };
    let step = |a: &Candidate, b: &Candidate| -> f64 {
        a.clamped
            .iter()
            .zip(&b.clamped)
            .map(|(x, y)| (x - y).powi(2))
            .sum()
    };
    let argmin = |v: &mut dyn Iterator<Item = (usize, f64)>| {
        v.min_by(|a, b| a.1.total_cmp(&b.1)).expect("candidates")
    };
    let starts: Vec<Option<usize>> = if wrap && n > 1 {
        (0..cands[0].len()).map(Some).collect()
    } else {
        vec![None]
    };
    let mut best: Option<(f64, Vec<usize>)> = None;
    for start in starts {
        let mut cost: Vec<f64> = cands[0]
            .iter()
            .enumerate()
            .map(|(k, c)| match start {
                Some(s) if s != k => f64::INFINITY,
                _ => node(c),
            })
            .collect();
        let mut back: Vec<Vec<usize>> = Vec::with_capacity(n);
        for f in 1..n {
            let mut next = Vec::with_capacity(cands[f].len());
            let mut from = Vec::with_capacity(cands[f].len());
            for c in &cands[f] {
                let (j, v) = argmin(
                    &mut cost
                        .iter()
                        .enumerate()
                        .map(|(j, &p)| (j, p + step(&cands[f - 1][j], c))),
                );
                next.push(v + node(c));
                from.push(j);
            }
            cost = next;
            back.push(from);
        }
        let (last, total) = argmin(&mut cost.iter().enumerate().map(|(k, &v)| {
            let close = start.map_or(0.0, |s| step(&cands[n - 1][k], &cands[0][s]));
            (k, v + close)
        }));
        if best.as_ref().is_none_or(|(b, _)| total < *b) {
            let mut path = vec![last];
            for from in back.iter().rev() {
                path.push(from[*path.last().expect("non-empty")]);
            }
            path.reverse();
            best = Some((total, path));
        }
    }
    best.expect("one start").1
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
        let m = std::sync::Arc::new(Model::signbot());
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
        let m = std::sync::Arc::new(Model::signbot());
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
        let m = std::sync::Arc::new(Model::signbot());
        // Neck turning steadily about the vertical through ±180°.
        let frames: Vec<Vec<f64>> = (0..40)
            .map(|i| {
                let a = -1.2 + 0.06 * i as f64;
                let mut f = identity_frame(BODY_COLUMNS);
                f[12..16].copy_from_slice(&[(a / 2.0).cos(), 0.0, (a / 2.0).sin(), 0.0]);
                f
            })
            .collect();
        let (clip, report) = import_str(&m, &file(&frames), "t", "t").unwrap();
        // The loop's seam is a jump in the source itself, not a switch of solution.
        assert!(report.jumps.is_empty(), "{report:?}");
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
        let m = std::sync::Arc::new(Model::signbot());
        let good = identity_frame(BODY_COLUMNS);
        let mut short = good.clone();
        short.pop();
        let e = import_str(&m, &file(&[good.clone(), short]), "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("w.txt: frame 1"), "{e}");
        let mut q = good.clone();
        q[8] = 0.3;
        let e = import_str(&m, &file(&[good.clone(), q]), "w.txt", "w").unwrap_err();
        assert!(
            e.to_string().contains("frame 1, columns 8..11 (chest)"),
            "{e}"
        );
        assert!(e.to_string().contains("norm"), "{e}");
        let e = import_str(&m, &file(&[vec![0.0; 20]]), "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("has 20 values; expected 44"), "{e}");
        assert!(e.to_string().contains("not a humanoid"), "{e}");
        let e = import_str(&m, "{\"Loop\": \"wrap\", \"Frames\": []}", "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("no frames"), "{e}");
        let e = import_str(&m, "{\"Frames\": [[1, 2,]]}", "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        // NaN cannot be written in JSON, but a huge number overflows to infinity.
        let text = file(std::slice::from_ref(&good)).replacen("0.9", "1e999", 1);
        let e = import_str(&m, &text, "w.txt", "w").unwrap_err();
        assert!(e.to_string().contains("w.txt"), "{e}");
    }

    /// DeepMimic's (w, x, y, z) for our rotation: our (x, y, z) is their (x, −z, y).
    fn to_deepmimic(r: &UnitQuaternion<f64>) -> [f64; 4] {
        let q = r.quaternion();
        [q.w, q.i, q.k, -q.j]
    }

    /// The right shoulder's kinematics and the model's rotation for angles (a, b, c).
    fn shoulder(m: &Model, side: &str, abc: [f64; 3]) -> UnitQuaternion<f64> {
        let g = m.groups().iter().position(|g| g.name == side).unwrap();
        let kin = &m.group_kinematics()[g];
        let mut q = m.zero_pose();
        for (&d, v) in kin.dofs().iter().zip(abc) {
            q[d] = v;
        }
        kin.rotation(&q)
    }

    /// The right shoulder's rotation in an imported frame.
    fn shoulder_of(m: &Model, side: &str, frame: &[f64]) -> UnitQuaternion<f64> {
        let g = m.groups().iter().position(|g| g.name == side).unwrap();
        m.group_kinematics()[g].rotation(frame)
    }

    fn shoulder_angles(m: &Model, frame: &[f64]) -> [f64; 3] {
        ["flexion", "abduction", "rotation"]
            .map(|j| frame[m.dof(&format!("right_shoulder_{j}_joint")).unwrap()])
    }

    #[test]
    fn off_unit_quaternions_are_normalised_and_counted() {
        let m = std::sync::Arc::new(Model::signbot());
        let mut unit = identity_frame(BODY_COLUMNS);
        let r = to_deepmimic(&shoulder(&m, "right_shoulder", [0.7, 0.3, -0.4]));
        unit[25..29].copy_from_slice(&r);
        let mut off = unit.clone();
        off[25..29].iter_mut().for_each(|x| *x *= 0.9859);
        off[12..16].iter_mut().for_each(|x| *x *= 1.008);
        let (a, ra) = import_str(&m, &file(&[unit.clone(), unit]), "t", "t").unwrap();
        let (b, rb) = import_str(&m, &file(&[off.clone(), off]), "t", "t").unwrap();
        assert_eq!(ra.normalised, 0);
        assert_eq!(rb.normalised, 4, "two quaternions in each of two frames");
        assert!((rb.max_norm_error - 0.0141).abs() < 1e-9, "{rb:?}");
        for (fa, fb) in a.frames.iter().zip(&b.frames) {
            for (x, y) in fa.iter().zip(fb) {
                assert!((x - y).abs() < 1e-12, "{x} vs {y}");
            }
        }
        let angles = shoulder_angles(&m, &b.frames[0]);
        assert!((angles[0] - 0.7).abs() < 1e-9 && (angles[2] + 0.4).abs() < 1e-9);
    }

    #[test]
    fn broken_quaternions_are_refused() {
        let m = std::sync::Arc::new(Model::signbot());
        let good = identity_frame(BODY_COLUMNS);
        for (scale, shown) in [
            (0.0, "norm 0.0000"),
            (1e-9, "norm 0.0000"),
            (1.6, "norm 1.6000"),
        ] {
            let mut bad = good.clone();
            bad[12..16].iter_mut().for_each(|x| *x *= scale);
            let e = import_str(&m, &file(&[good.clone(), bad]), "z.txt", "z").unwrap_err();
            let e = e.to_string();
            assert!(e.contains("z.txt: frame 1, columns 12..15 (neck)"), "{e}");
            assert!(e.contains(shown), "{e}");
        }
    }

    #[test]
    fn varying_frame_durations_are_resampled() {
        let m = std::sync::Arc::new(Model::signbot());
        let elbow = m.dof("right_elbow_joint").unwrap();
        let frames: Vec<Vec<f64>> = [
            (1.0 / 30.0, 0.0),
            (2.0 / 30.0, 0.3),
            (1.0 / 30.0, 0.9),
            (0.0, 1.2),
        ]
        .iter()
        .map(|&(dt, e)| {
            let mut f = identity_frame(BODY_COLUMNS);
            f[0] = dt;
            f[29] = e;
            let r = to_deepmimic(&shoulder(&m, "right_shoulder", [e, 0.0, 0.0]));
            f[25..29].copy_from_slice(&r);
            f
        })
        .collect();
        let (clip, report) = import_str(&m, &file(&frames), "t", "t").unwrap();
        assert_eq!(report.source_frames, 4);
        assert_eq!(report.resampled, Some((1.0 / 30.0, 2.0 / 30.0)));
        assert!((clip.fps - 30.0).abs() < 1e-9, "the median duration");
        // Starts 0, 1/30, 3/30, 4/30 s become 0..=4/30 in steps of 1/30.
        let got: Vec<f64> = clip.frames.iter().map(|f| f[elbow]).collect();
        for (g, w) in got.iter().zip([0.0, 0.3, 0.6, 0.9, 1.2]) {
            assert!((g - w).abs() < 1e-9, "{got:?}");
        }
        // The shoulder turns at a steady rate, so the interpolated rotation is exact.
        let flex = shoulder_angles(&m, &clip.frames[2])[0];
        assert!((flex - 0.6).abs() < 1e-3, "{flex}");
        let mut zero = frames.clone();
        zero[1][0] = 0.0;
        let e = import_str(&m, &file(&zero), "d.txt", "d").unwrap_err();
        assert!(
            e.to_string().contains("d.txt: frame 1, column 0 (dt)"),
            "{e}"
        );
        // One absurd duration would make thousands of frames: refused, naming it.
        let mut long = frames.clone();
        long[2][0] = 100.0;
        let e = import_str(&m, &file(&long), "d.txt", "d").unwrap_err();
        assert!(
            e.to_string().contains("d.txt: frame 2, column 0 (dt)"),
            "{e}"
        );
        assert!(e.to_string().contains("too long"), "{e}");
    }

    #[test]
    fn arm_overhead_returns_to_in_limit_angles_after_a_full_twist() {
        // Arm overhead (flexion 2.8), twisting a full turn about its own axis in 1 s: the
        // twist passes the ±1.6 rad limit, and the continuous angles would end 2π from the
        // start.
        let m = std::sync::Arc::new(Model::signbot());
        let n = 61;
        let twist = |i: usize| TAU * i as f64 / (n - 1) as f64;
        let targets: Vec<UnitQuaternion<f64>> = (0..n)
            .map(|i| shoulder(&m, "right_shoulder", [2.8, 0.2, twist(i)]))
            .collect();
        let frames: Vec<Vec<f64>> = targets
            .iter()
            .map(|r| {
                let mut f = identity_frame(BODY_COLUMNS);
                f[0] = 1.0 / 60.0;
                f[25..29].copy_from_slice(&to_deepmimic(r));
                f
            })
            .collect();
        let text = serde_json::json!({"Loop": "none", "Frames": frames}).to_string();
        let (clip, report) = import_str(&m, &text, "t", "t").unwrap();
        let mut ramped = 0;
        for (i, (f, r)) in clip.frames.iter().zip(&targets).enumerate() {
            for (d, dof) in m.dofs().iter().enumerate() {
                assert!(
                    f[d] >= dof.lower && f[d] <= dof.upper,
                    "frame {i}: {}",
                    dof.name
                );
            }
            // Where the twist is within its limits (mod 2π) the rotation is exact; elsewhere
            // it is off by no more than the twist's excess, but for the ramp over the jump.
            let wrapped = twist(i) - TAU * (twist(i) / TAU).round();
            let excess = (wrapped.abs() - 1.6).max(0.0);
            let err = shoulder_of(&m, "right_shoulder", f).angle_to(r);
            if err > excess + 1e-9 {
                ramped += 1;
            }
        }
        // The one jump, 1.6 to −1.6 rad of twist, spread over 0.05 s either side: the 4
        // frames inside the ramp differ from the source, and no step exceeds a fifth of it.
        assert_eq!(report.jumps, vec![("right_shoulder".to_string(), 1)]);
        assert_eq!(ramped, 4);
        for w in clip.frames.windows(2) {
            let (a, b) = (shoulder_angles(&m, &w[0]), shoulder_angles(&m, &w[1]));
            assert!(
                a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 0.65),
                "{a:?} -> {b:?}"
            );
        }
        let last = shoulder_angles(&m, &clip.frames[n - 1]);
        assert!(
            (last[0] - 2.8).abs() < 1e-9 && last[2].abs() < 1e-9,
            "{last:?}"
        );
    }

    #[test]
    fn a_small_excursion_is_clamped_rather_than_switched() {
        // Abduction 1.56 is within 0.04 of the singularity, where the other Euler solution,
        // (a + π, π − b, c − π), is also within the abduction limit: when the twist briefly
        // passes 1.6 that solution fits, but switching to it and back is two jumps of π.
        let m = std::sync::Arc::new(Model::signbot());
        let n = 30;
        let c = |i: usize| 1.0 + 0.7 * (PI * i as f64 / (n - 1) as f64).sin();
        let frames: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut f = identity_frame(BODY_COLUMNS);
                let r = shoulder(&m, "right_shoulder", [-1.0, 1.56, c(i)]);
                f[25..29].copy_from_slice(&to_deepmimic(&r));
                f
            })
            .collect();
        let text = serde_json::json!({"Loop": "none", "Frames": frames}).to_string();
        let (clip, report) = import_str(&m, &text, "t", "t").unwrap();
        assert!(report.jumps.is_empty(), "{report:?}");
        for w in clip.frames.windows(2) {
            let (a, b) = (shoulder_angles(&m, &w[0]), shoulder_angles(&m, &w[1]));
            assert!(
                a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 0.1),
                "{a:?} -> {b:?}"
            );
        }
        let rot = m.dof("right_shoulder_rotation_joint").unwrap();
        let worst = report
            .clamped
            .iter()
            .find(|(j, ..)| j == &m.dofs()[rot].name);
        assert!(
            worst.is_some_and(|(_, _, e)| *e <= 0.1 + 1e-9),
            "{report:?}"
        );
    }

    #[test]
    fn ramps_span_the_seam_of_a_loop() {
        let line = |n: usize| (0..n).map(|i| vec![i as f64, 7.0]).collect::<Vec<_>>();
        // A jump into frame 0 of a 10-frame loop, two frames either side: 8 .. 1 around
        // the seam, so frames 9 and 0 move onto the line from 8.0 to 1.0; DoF 1 untouched.
        let mut f = line(10);
        ramp(&mut f, &[0], 0, 2, true);
        let got: Vec<f64> = f.iter().map(|r| r[0]).collect();
        let want = [
            8.0 - 14.0 / 3.0,
            1.0,
            2.0,
            3.0,
            4.0,
            5.0,
            6.0,
            7.0,
            8.0,
            8.0 - 7.0 / 3.0,
        ];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        assert!(f.iter().all(|r| r[1] == 7.0));
        // Without a loop the window stops at the first frame; too short a clip is left alone.
        let mut f = line(10);
        f.iter_mut().skip(1).for_each(|r| r[0] += 10.0);
        ramp(&mut f, &[0], 1, 3, false);
        let got: Vec<f64> = f.iter().map(|r| r[0]).collect();
        assert_eq!(
            got[..5],
            [0.0, 13.0 / 3.0, 26.0 / 3.0, 13.0, 14.0],
            "{got:?}"
        );
        let mut f = line(4);
        f[2][0] = 9.0;
        let before = f.clone();
        ramp(&mut f, &[0], 2, 2, true);
        assert_eq!(f, before);
    }

    proptest::proptest! {
        /// Any in-limit shoulder pose imports without clamping and with its exact rotation.
        #[test]
        fn in_limit_shoulders_import_exactly(
            a in -1.2f64..3.1, b in -0.8f64..1.6, c in -1.6f64..1.6, left in proptest::bool::ANY,
        ) {
            let m = std::sync::Arc::new(Model::signbot());
            let side = if left { "left_shoulder" } else { "right_shoulder" };
            let r = shoulder(&m, side, [a, b, c]);
            let mut f = identity_frame(BODY_COLUMNS);
            let col = if left { 39 } else { 25 };
            f[col..col + 4].copy_from_slice(&to_deepmimic(&r));
            let (clip, report) = import_str(&m, &file(&[f]), "t", "t").unwrap();
            proptest::prop_assert!(report.clamped.is_empty(), "{:?}", report);
            proptest::prop_assert!(shoulder_of(&m, side, &clip.frames[0]).angle_to(&r) < 1e-9);
        }
    }
}
