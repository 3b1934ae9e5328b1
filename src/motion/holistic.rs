//! Import of MediaPipe Holistic keypoints (read from `.pose` files by [`super::pose`]) into a
//! clip: real signers' hands retargeted onto signbot's body.
//!
//! Per frame and hand, the 21 hand landmarks become joint angles in three steps:
//!
//! - **Hand frame.** Image axes (x right, y down, z away from the camera) become body axes
//!   (x forward, y to the signer's left, z up) for a signer facing the camera. MediaPipe's
//!   hand depth is relative and left unscaled by the packagers of these files, so one depth
//!   factor per clip and hand is found that keeps the 21 bone lengths most constant over the
//!   clip. The wrist, index and little-finger knuckles then give the hand's orientation: z
//!   from the middle knuckle to the wrist, x toward the index (thumb) side, y = z × x. The
//!   same points on signbot's own hand give that frame turned about 5° from `hand_link` (the
//!   middle knuckle is 8 mm to the thumb side of the wrist axis); that turn is undone, so the
//!   result is the orientation of signbot's `hand_link`.
//! - **Fingers**, by vector retargeting (as dex-retargeting does, written here for signbot's
//!   hand): for each finger, the abduction (thumb: opposition) and three flexions whose bone
//!   directions, in the hand frame, best match the signer's three bones, within the joint
//!   limits, by damped Gauss-Newton from the previous frame's solution. Directions rather than
//!   positions, so the signer's hand size does not matter.
//! - **Arm**, by [`crate::model::ik`] on the arm chain (shoulder, elbow, forearm roll, wrist):
//!   the wrist at a target position and the hand in the measured orientation. A single camera
//!   gives the wrist's sideways and vertical position relative to the shoulders but not its
//!   depth (the packaged files flatten body depth altogether), so the wrist is put `depth`
//!   in front of the shoulders. [`Placement::Recorded`] keeps the signer's wrist position
//!   relative to the shoulder midpoint (scaled by shoulder width); [`Placement::Neutral`]
//!   moves the clip's mean wrist position to a fixed point in front of the shoulder at
//!   shoulder height and keeps the motion around it (so J and Z keep their paths). Frames
//!   whose shoulders went undetected take them from the neighbouring frames; a file without
//!   shoulders at all is placed as by Neutral, its scale taken from the palm's length.
//!
//! Frames where a hand was not detected (confidence 0), lies implausibly far from the body or
//! is implausibly large (a point farther from the wrist than the shoulders are wide: the two
//! `gss` files of spoken-to-signed with coordinates in the thousands) are filled by linear
//! interpolation in joint space, held at the ends; a zero-phase Gaussian
//! (σ in frames, default 1) removes jitter, as for FrankMocap. Because every solver works
//! inside the joint limits, the final clamp moves nothing beyond rounding; what the body could
//! not reach shows instead as fit residuals in the [`Report`]. A hand that is not imported
//! (absent from the file, or not asked for) and the torso hold signbot's rest pose.

use super::pose::PoseFile;
use super::sign::rest_pose;
use super::{frankmocap::gaussian, Clip, LoopMode, MotionError};
use crate::model::ik::{self, IkGoal, IkOptions};
use crate::model::Model;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::path::Path;

/// MediaPipe's 21 hand landmarks, in file order.
pub const HAND_POINTS: [&str; 21] = [
    "WRIST",
    "THUMB_CMC",
    "THUMB_MCP",
    "THUMB_IP",
    "THUMB_TIP",
    "INDEX_FINGER_MCP",
    "INDEX_FINGER_PIP",
    "INDEX_FINGER_DIP",
    "INDEX_FINGER_TIP",
    "MIDDLE_FINGER_MCP",
    "MIDDLE_FINGER_PIP",
    "MIDDLE_FINGER_DIP",
    "MIDDLE_FINGER_TIP",
    "RING_FINGER_MCP",
    "RING_FINGER_PIP",
    "RING_FINGER_DIP",
    "RING_FINGER_TIP",
    "PINKY_MCP",
    "PINKY_PIP",
    "PINKY_DIP",
    "PINKY_TIP",
];

/// Bones as (from, to) landmark indices: thumb, index, middle, ring, little; three each.
const FINGER_BONES: [[(usize, usize); 3]; 5] = [
    [(1, 2), (2, 3), (3, 4)],
    [(5, 6), (6, 7), (7, 8)],
    [(9, 10), (10, 11), (11, 12)],
    [(13, 14), (14, 15), (15, 16)],
    [(17, 18), (18, 19), (19, 20)],
];

/// Every bone of the hand (MediaPipe's 21 hand connections), for the depth fit.
const ALL_BONES: [(usize, usize); 21] = [
    (0, 1),
    (1, 2),
    (2, 3),
    (3, 4),
    (0, 5),
    (5, 6),
    (6, 7),
    (7, 8),
    (5, 9),
    (9, 10),
    (10, 11),
    (11, 12),
    (9, 13),
    (13, 14),
    (14, 15),
    (15, 16),
    (13, 17),
    (0, 17),
    (17, 18),
    (18, 19),
    (19, 20),
];

/// Which hands to import.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hands {
    /// Every hand the file has data for.
    Auto,
    /// The right hand only (an error if it is never detected).
    Right,
    /// The left hand only (an error if it is never detected).
    Left,
    /// Both (an error if either is never detected).
    Both,
}

crate::choice::choice!(Hands, "hands", {
    Hands::Auto => "auto",
    Hands::Right => "right",
    Hands::Left => "left",
    Hands::Both => "both",
});

/// Where the wrist goes (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placement {
    /// The signer's wrist position relative to the shoulders (as [`Placement::Neutral`] in a
    /// file without shoulders).
    Recorded,
    /// The clip's mean wrist position in front of the shoulder at shoulder height.
    Neutral,
}

crate::choice::choice!(Placement, "wrist placement", {
    Placement::Recorded => "recorded",
    Placement::Neutral => "neutral",
});

/// Import settings.
#[derive(Clone, Debug)]
pub struct Options {
    /// Hands to import.
    pub hands: Hands,
    /// Frame rate; `None` takes the file's.
    pub fps: Option<f64>,
    /// Gaussian smoothing in frames, 0 (none) to 20.
    pub smooth: f64,
    /// Which person of the file.
    pub person: usize,
    /// How far in front of the shoulders the wrist is placed (m).
    pub depth: f64,
    /// Where the wrist goes.
    pub placement: Placement,
    /// Loop mode of the clip.
    pub loop_mode: LoopMode,
    /// Keep only the frames from the hand's arrival to its departure (see `still_span`).
    pub trim: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            hands: Hands::Auto,
            fps: None,
            smooth: 1.0,
            person: 0,
            depth: 0.30,
            placement: Placement::Recorded,
            loop_mode: LoopMode::None,
            trim: false,
        }
    }
}

/// How one hand was imported.
#[derive(Clone, Debug, PartialEq)]
pub struct HandReport {
    /// `right` or `left`.
    pub side: &'static str,
    /// Frames in which the hand was detected (the others are interpolated).
    pub detected: usize,
    /// Depth factor applied to the hand's z (see the module documentation).
    pub depth_scale: f64,
    /// Mean angle (°) between the signer's finger bones and signbot's after the fit.
    pub bone_error_deg: f64,
    /// Largest distance (m) between the wrist target and where the arm put it.
    pub wrist_error_m: f64,
    /// Largest hand orientation error (°) the arm was left with.
    pub orientation_error_deg: f64,
}

/// What the import found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Frames in the clip.
    pub frames: usize,
    /// Frame rate of the clip.
    pub fps: f64,
    /// Frames cut at the start and at the end by [`Options::trim`].
    pub trimmed: (usize, usize),
    /// The hands imported.
    pub hands: Vec<HandReport>,
    /// Per joint: frames clamped into the limits and the largest excess (rad).
    pub clamped: Vec<(String, usize, f64)>,
}

/// Our metres per unit of the file, and the recorded shoulder midpoint per frame.
struct Scale {
    metres_per_unit: f64,
    shoulder_mid: Vec<Option<Vector3<f64>>>,
}

/// Image axes (x right, y down, z away from the camera) to body axes.
fn body_axes(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(-p[2], p[0], -p[1])
}

/// Reads a `.pose` file and imports it.
pub fn import_file(
    model: &Model,
    path: &Path,
    opts: &Options,
) -> Result<(Clip, Report), MotionError> {
    let origin = path.display().to_string();
    let pose = PoseFile::load(path).map_err(|e| MotionError::Bad {
        path: origin.clone(),
        place: "file".into(),
        problem: pose_problem(&e.to_string(), &origin),
    })?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "pose".into());
    import(model, &pose, &origin, &name, opts)
}

/// The reader's message without its leading file name (the import error adds it).
fn pose_problem(message: &str, origin: &str) -> String {
    message
        .strip_prefix(origin)
        .and_then(|m| m.strip_prefix(": "))
        .unwrap_or(message)
        .to_owned()
}

/// Imports keypoints already read; `origin` names them in errors, `name` names the clip.
pub fn import(
    model: &Model,
    pose: &PoseFile,
    origin: &str,
    name: &str,
    opts: &Options,
) -> Result<(Clip, Report), MotionError> {
    let fps = checked_fps(pose, opts, origin)?;
    let scale = scale(pose, opts.person);
    let found = found_hands(model, pose, opts, &scale, origin)?;
    let span = kept_span(&found, scale.metres_per_unit, pose.frames, opts.trim, fps);
    let range = span.0..span.1 + 1;
    let scale = Scale {
        metres_per_unit: scale.metres_per_unit,
        shoulder_mid: scale.shoulder_mid[range.clone()].to_vec(),
    };
    let rest = rest_pose(model);
    let n_frames = range.len();
    let mut frames = vec![rest.clone(); n_frames];
    let mut report = Report {
        frames: n_frames,
        fps,
        trimmed: (span.0, pose.frames - 1 - span.1),
        ..Report::default()
    };
    for hand in found {
        let raw = &hand.raw[range.clone()];
        if raw.iter().all(|f| f.is_none()) {
            continue; // this hand is only seen outside the other hand's still span
        }
        let depth = (hand.depth, hand.knuckles);
        let result = retarget_hand(model, hand.side, raw, depth, &scale, opts, &rest)
            .map_err(|problem| bad(origin, &hand.component, problem))?;
        for (f, q) in frames.iter_mut().zip(&result.frames) {
            for &d in &result.dofs {
                f[d] = q[d];
            }
        }
        report.hands.push(result.report);
    }
    smooth_and_clamp(model, &mut frames, opts.smooth, &mut report);
    let clip = Clip::new(
        name,
        fps,
        opts.loop_mode,
        model.dof_names(),
        frames,
        &format!("MediaPipe Holistic keypoints in {origin}"),
    )?;
    Ok((clip, report))
}

/// An unusable value in `origin` at `place`.
fn bad(origin: &str, place: &str, problem: String) -> MotionError {
    MotionError::Bad {
        path: origin.into(),
        place: place.into(),
        problem,
    }
}

/// The clip's frame rate, once the options and the file's people and frames are checked.
fn checked_fps(pose: &PoseFile, opts: &Options, origin: &str) -> Result<f64, MotionError> {
    let bad = |place: &str, problem: String| bad(origin, place, problem);
    let fps = opts.fps.unwrap_or(pose.fps);
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(bad(
            "fps",
            format!("{fps} is not a frame rate (give one with --fps)"),
        ));
    }
    if !(opts.depth.is_finite() && (0.05..=0.6).contains(&opts.depth)) {
        return Err(bad(
            "depth",
            format!("{} m is not between 0.05 and 0.6", opts.depth),
        ));
    }
    if !(opts.smooth.is_finite() && (0.0..=20.0).contains(&opts.smooth)) {
        return Err(bad(
            "smooth",
            format!("{} frames is not between 0 and 20", opts.smooth),
        ));
    }
    if pose.people == 0 {
        return Err(bad("people", "the file holds no people".into()));
    }
    if opts.person >= pose.people {
        return Err(bad(
            "people",
            format!(
                "person {} asked for, the file holds {}",
                opts.person, pose.people
            ),
        ));
    }
    if pose.frames == 0 {
        return Err(bad("frames", "the file holds no frames".into()));
    }
    Ok(fps)
}

/// A hand with data in the file.
struct FoundHand {
    side: &'static str,
    /// The file's component, `RIGHT_HAND_LANDMARKS` or `LEFT_HAND_LANDMARKS`.
    component: String,
    /// Landmarks per frame (see [`hand_frames`]).
    raw: Vec<Option<Vec<[f64; 3]>>>,
    /// Depth factor of the hand's z.
    depth: f64,
    /// The knuckles' frame in the hand link's (see [`reference_hand`]).
    knuckles: UnitQuaternion<f64>,
}

/// The hands asked for that have data; for Auto, those absent or never detected are skipped.
fn found_hands(
    model: &Model,
    pose: &PoseFile,
    opts: &Options,
    scale: &Scale,
    origin: &str,
) -> Result<Vec<FoundHand>, MotionError> {
    let bad = |place: &str, problem: String| bad(origin, place, problem);
    let sides: &[&'static str] = match opts.hands {
        Hands::Right => &["right"],
        Hands::Left => &["left"],
        Hands::Auto | Hands::Both => &["right", "left"],
    };
    // For Auto, the components that are not in the file and those never detected.
    let mut found = Vec::new();
    let (mut absent, mut undetected) = (Vec::new(), Vec::new());
    for &side in sides {
        let component = format!("{}_HAND_LANDMARKS", side.to_uppercase());
        let points = hand_points(pose, &component).map_err(|(field, p)| bad(&field, p))?;
        let Some(points) = points else {
            if opts.hands == Hands::Auto {
                absent.push(component);
                continue;
            }
            return Err(bad(
                &component,
                "missing from the file's components (all 21 MediaPipe hand points are needed)"
                    .into(),
            ));
        };
        let raw = hand_frames(pose, opts.person, &points, scale);
        if raw.iter().all(|f| f.is_none()) {
            if opts.hands == Hands::Auto {
                undetected.push(component);
                continue;
            }
            return Err(bad(
                &component,
                format!(
                    "the {side} hand is never detected: all-zero (confidence 0) in all {} frame(s)",
                    pose.frames
                ),
            ));
        }
        let (bones, knuckles) = reference_hand(model, side).map_err(|p| bad(&component, p))?;
        let depth = depth_scale(&raw, &bones);
        found.push(FoundHand {
            side,
            component,
            raw,
            depth,
            knuckles,
        });
    }
    if found.is_empty() {
        return Err(bad("hands", no_hand_problem(pose, &absent, &undetected)));
    }
    Ok(found)
}

/// Why no hand can be imported: none in the file, or none ever detected.
fn no_hand_problem(pose: &PoseFile, absent: &[String], undetected: &[String]) -> String {
    if undetected.is_empty() {
        let names: Vec<&str> = pose.components.iter().map(|c| c.name.as_str()).collect();
        format!(
            "the file has neither RIGHT_HAND_LANDMARKS nor LEFT_HAND_LANDMARKS (its components: {})",
            names.join(", ")
        )
    } else {
        let missing = if absent.is_empty() {
            String::new()
        } else {
            format!(" ({} is not in the file)", absent.join(", "))
        };
        format!(
            "no hand is ever detected: {} all-zero (confidence 0) in all {} frame(s){missing}",
            undetected.join(" and "),
            pose.frames
        )
    }
}

/// First and last frame kept: with `trim`, the hands' still spans joined, else all `frames`.
fn kept_span(
    found: &[FoundHand],
    metres: f64,
    frames: usize,
    trim: bool,
    fps: f64,
) -> (usize, usize) {
    if trim {
        found
            .iter()
            .map(|h| still_span(&h.raw, h.depth, metres, fps))
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
            .expect("a hand")
    } else {
        (0, frames - 1)
    }
}

/// Smooths every joint's track, then makes sure of the limits (counting clamps in the report).
fn smooth_and_clamp(model: &Model, frames: &mut [Vec<f64>], smooth: f64, report: &mut Report) {
    for (d, dof) in model.dofs().iter().enumerate() {
        let track: Vec<f64> = frames.iter().map(|f| f[d]).collect();
        let smoothed = gaussian(&track, smooth);
        let (mut count, mut worst) = (0, 0.0f64);
        for (f, v) in frames.iter_mut().zip(smoothed) {
            let c = dof.clamp(v);
            if (c - v).abs() > 1e-9 {
                count += 1;
                worst = worst.max((c - v).abs());
            }
            // A micro-radian is far below what a camera resolves; it keeps files small.
            f[d] = (c * 1e6).round() / 1e6;
        }
        if count > 0 {
            report.clamped.push((dof.name.clone(), count, worst));
        }
    }
}

/// Point indices of a hand component, in [`HAND_POINTS`] order; `None` if the file has no
/// such component, an error (field, problem) if it lacks a point or has no z.
fn hand_points(pose: &PoseFile, component: &str) -> Result<Option<Vec<usize>>, (String, String)> {
    let Some((_, c)) = pose.component(component) else {
        return Ok(None);
    };
    let coordinates = c.format.chars().count().saturating_sub(1);
    if coordinates < 3 {
        return Err((
            format!("{component}.format"),
            format!(
                "{}: {coordinates} coordinates a point; hands need x, y and z",
                c.format
            ),
        ));
    }
    HAND_POINTS
        .iter()
        .map(|p| {
            pose.point_index(component, p).ok_or_else(|| {
                (
                    component.to_owned(),
                    format!("has no point {p} (all 21 MediaPipe hand points are needed)"),
                )
            })
        })
        .collect::<Result<Vec<usize>, _>>()
        .map(Some)
}

/// Speed (m/s, on signbot's scale) under which the wrist, and the fingertips relative to the
/// hand, count as still.
const STILL_SPEED: f64 = 0.4;

/// The frames from the hand's arrival to its departure: recordings of a single sign or
/// letter start with the hand rising into place and its fingers taking their shape, and end
/// with it dropping away; that is a transition, not the sign. Arrival is the first frame from
/// which both the wrist and the fingertips (in the hand's own frame, so a turning hand is
/// not a changing shape) move slower than [`STILL_SPEED`]; departure the last frame reached
/// that slowly. Movement in between (J, Z) is kept.
fn still_span(
    raw: &[Option<Vec<[f64; 3]>>],
    depth: f64,
    metres_per_unit: f64,
    fps: f64,
) -> (usize, usize) {
    let scale = if metres_per_unit > 0.0 {
        metres_per_unit
    } else {
        // No shoulders: the palm's length instead.
        let palms: Vec<f64> = raw
            .iter()
            .flatten()
            .map(|p| ((p[9][0] - p[0][0]).powi(2) + (p[9][1] - p[0][1]).powi(2)).sqrt())
            .collect();
        PALM_LENGTH * palms.len() as f64 / palms.iter().sum::<f64>().max(1e-9)
    };
    // Per detected frame: the wrist in the image plane, and the fingertips in the hand frame.
    let seen: Vec<(usize, Vector3<f64>, Vec<Vector3<f64>>)> = raw
        .iter()
        .enumerate()
        .filter_map(|(f, p)| {
            let p = p.as_ref()?;
            let body: Vec<Vector3<f64>> = p
                .iter()
                .map(|v| body_axes([v[0], v[1], v[2] * depth]) * scale)
                .collect();
            let inv = hand_rotation(&body)?.inverse();
            let tips = [4, 8, 12, 16, 20]
                .iter()
                .map(|&t| inv * (body[t] - body[0]))
                .collect();
            let wrist = Vector3::new(0.0, body[0].y, body[0].z);
            Some((f, wrist, tips))
        })
        .collect();
    if seen.is_empty() {
        let all: Vec<usize> = (0..raw.len()).filter(|&f| raw[f].is_some()).collect();
        return (all[0], all[all.len() - 1]);
    }
    type Seen = (usize, Vector3<f64>, Vec<Vector3<f64>>);
    let slow = |a: &Seen, b: &Seen| {
        let dt = (b.0 - a.0) as f64 / fps;
        let tips =
            a.2.iter()
                .zip(&b.2)
                .map(|(x, y)| (x - y).norm())
                .fold(0.0, f64::max);
        (b.1 - a.1).norm() / dt <= STILL_SPEED && tips / dt <= STILL_SPEED
    };
    let first = seen.windows(2).find(|w| slow(&w[0], &w[1])).map(|w| w[0].0);
    let last = seen
        .windows(2)
        .rev()
        .find(|w| slow(&w[0], &w[1]))
        .map(|w| w[1].0);
    match (first, last) {
        (Some(a), Some(b)) if a < b => (a, b),
        // Never still: keep everything where the hand is seen.
        _ => (seen[0].0, seen[seen.len() - 1].0),
    }
}

/// Metres per file unit from the shoulders (else from the hand's size), and the shoulder
/// midpoint per frame.
fn scale(pose: &PoseFile, person: usize) -> Scale {
    let ls = pose.point_index("POSE_LANDMARKS", "LEFT_SHOULDER");
    let rs = pose.point_index("POSE_LANDMARKS", "RIGHT_SHOULDER");
    let mut widths = Vec::new();
    let mut mids: Vec<Option<Vector3<f64>>> = Vec::with_capacity(pose.frames);
    for f in 0..pose.frames {
        let mid = match (ls, rs) {
            (Some(l), Some(r)) => match (point(pose, f, person, l), point(pose, f, person, r)) {
                (Some(a), Some(b)) => {
                    // Width in the image plane: body depth is unreliable.
                    let w = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                    (w > 1e-6).then(|| {
                        widths.push(w);
                        body_axes([(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, 0.0])
                    })
                }
                _ => None,
            },
            _ => None,
        };
        mids.push(mid);
    }
    // A frame whose shoulders went undetected takes them from its neighbours (held at the
    // ends), so that its wrist keeps its place relative to the body.
    let known: Vec<usize> = (0..mids.len()).filter(|&f| mids[f].is_some()).collect();
    if !known.is_empty() {
        let filled: Vec<Option<Vector3<f64>>> = (0..mids.len())
            .map(|f| {
                let at = |i: usize| mids[i].expect("known");
                Some(match known.binary_search(&f) {
                    Ok(_) => at(f),
                    Err(pos) => match (pos.checked_sub(1).map(|p| known[p]), known.get(pos)) {
                        (Some(a), Some(&b)) => {
                            at(a) + (at(b) - at(a)) * ((f - a) as f64 / (b - a) as f64)
                        }
                        (Some(a), None) => at(a),
                        (None, Some(&b)) => at(b),
                        (None, None) => unreachable!("known is not empty"),
                    },
                })
            })
            .collect();
        mids = filled;
    }
    widths.sort_by(f64::total_cmp);
    let metres_per_unit = match widths.get(widths.len() / 2) {
        Some(w) => SHOULDER_WIDTH / w,
        None => 0.0, // decided per hand from its size
    };
    Scale {
        metres_per_unit,
        shoulder_mid: mids,
    }
}

/// signbot's shoulder width (m): between the shoulder joints of `urdf/generate.py`.
const SHOULDER_WIDTH: f64 = 0.35;
/// Wrist to middle knuckle of signbot's hand (m), for files without shoulders.
const PALM_LENGTH: f64 = 0.093;

/// A point if detected and finite.
fn point(pose: &PoseFile, frame: usize, person: usize, index: usize) -> Option<[f64; 3]> {
    let c = pose.confidence(frame, person, index)?;
    let p = pose.point(frame, person, index)?;
    // Shoulders need no z; hands are checked to have one (`hand_points`).
    let at = |i: usize| p.get(i).map_or(0.0, |&v| v as f64);
    let v = [at(0), at(1), at(2)];
    (c > 0.0 && v.iter().all(|x| x.is_finite())).then_some(v)
}

/// The hand's 21 points per frame (file units, z unscaled), `None` where it is missing or
/// implausible: far from the shoulders or larger than the body.
fn hand_frames(
    pose: &PoseFile,
    person: usize,
    points: &[usize],
    scale: &Scale,
) -> Vec<Option<Vec<[f64; 3]>>> {
    (0..pose.frames)
        .map(|f| {
            let pts: Option<Vec<[f64; 3]>> =
                points.iter().map(|&i| point(pose, f, person, i)).collect();
            let pts = pts?;
            if let (Some(mid), true) = (scale.shoulder_mid[f], scale.metres_per_unit > 0.0) {
                // More than 1.5 m from the shoulders, or a point farther from the wrist (in
                // the image) than the shoulders are wide (a hand is half that long): an
                // estimation error, not a hand.
                let w = body_axes([pts[0][0], pts[0][1], 0.0]);
                let size = pts
                    .iter()
                    .map(|p| (p[0] - pts[0][0]).hypot(p[1] - pts[0][1]))
                    .fold(0.0, f64::max);
                if (w - mid).norm() * scale.metres_per_unit > 1.5
                    || size * scale.metres_per_unit > SHOULDER_WIDTH
                {
                    return None;
                }
            }
            Some(pts)
        })
        .collect()
}

/// The links of signbot's hand whose origins MediaPipe's 21 points mark, in [`HAND_POINTS`]
/// order: the wrist is `hand_link`, a finger's knuckle its proximal link, and so on to the tip.
fn landmark_links(model: &Model, side: &str) -> Result<[usize; 21], String> {
    let link = |n: &str| {
        model
            .link(&format!("{side}_{n}"))
            .map_err(|e| e.to_string())
    };
    let mut points = [link("hand_link")?; 21];
    let mut k = 1;
    for l in ["metacarpal_link", "proximal_link", "distal_link", "tip"] {
        points[k] = link(&format!("thumb_{l}"))?;
        k += 1;
    }
    for finger in ["index", "middle", "ring", "little"] {
        for l in ["proximal_link", "intermediate_link", "distal_link", "tip"] {
            points[k] = link(&format!("{finger}_{l}"))?;
            k += 1;
        }
    }
    Ok(points)
}

/// signbot's hand measured at the points MediaPipe marks (in the zero pose): the length of
/// each of [`ALL_BONES`], so that the depth fit knows what a hand's proportions are, and the
/// orientation of the frame [`hand_rotation`] builds from them, in `hand_link`'s coordinates
/// (not the identity: the middle knuckle lies 8 mm to the thumb side of the wrist axis).
fn reference_hand(model: &Model, side: &str) -> Result<([f64; 21], UnitQuaternion<f64>), String> {
    let points = landmark_links(model, side)?;
    let poses = model.link_poses(&model.zero_pose());
    let inv = poses[points[0]].inverse();
    let local: Vec<Vector3<f64>> = points
        .iter()
        .map(|&l| {
            inv.transform_point(&poses[l].translation.vector.into())
                .coords
        })
        .collect();
    let mut bones = [0.0; 21];
    for (o, &(a, b)) in bones.iter_mut().zip(&ALL_BONES) {
        *o = (local[b] - local[a]).norm();
    }
    let frame = hand_rotation(&local)
        .ok_or_else(|| format!("the model's {side} hand has coincident knuckles"))?;
    Ok((bones, frame))
}

/// The depth factor for the hand's z. A bone pointing toward the camera looks short in the
/// image; with the right factor every frame's 3D bone lengths are one hand's, so the factor
/// is the one under which each frame's bones best fit signbot's hand proportions at that
/// frame's best size (least squares, relative to the size), summed over the frames.
fn depth_scale(raw: &[Option<Vec<[f64; 3]>>], reference: &[f64; 21]) -> f64 {
    let frames: Vec<&Vec<[f64; 3]>> = raw.iter().flatten().collect();
    let ref_sq: f64 = reference.iter().map(|l| l * l).sum();
    let cost = |s: f64| -> f64 {
        let mut total = 0.0;
        for p in &frames {
            let lengths: Vec<f64> = ALL_BONES
                .iter()
                .map(|&(a, b)| {
                    let d = [
                        p[b][0] - p[a][0],
                        p[b][1] - p[a][1],
                        (p[b][2] - p[a][2]) * s,
                    ];
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                })
                .collect();
            let k = lengths
                .iter()
                .zip(reference)
                .map(|(l, r)| l * r)
                .sum::<f64>()
                / ref_sq;
            if k > 1e-12 {
                let misfit: f64 = lengths
                    .iter()
                    .zip(reference)
                    .map(|(l, r)| (l - k * r).powi(2))
                    .sum();
                total += misfit / (k * k * ref_sq);
            }
        }
        total
    };
    // A coarse log grid, then golden-section refinement around the best.
    let grid: Vec<f64> = (0..=60)
        .map(|i| 10f64.powf(1.0 + 3.0 * i as f64 / 60.0))
        .collect();
    let best = (0..grid.len())
        .min_by(|&a, &b| cost(grid[a]).total_cmp(&cost(grid[b])))
        .expect("grid");
    let (mut lo, mut hi) = (
        grid[best.saturating_sub(1)],
        grid[(best + 1).min(grid.len() - 1)],
    );
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..40 {
        let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if cost(a) < cost(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    (lo + hi) / 2.0
}

/// A retargeted hand and arm.
struct HandResult {
    /// The DoFs this hand sets (arm and fingers of its side).
    dofs: Vec<usize>,
    /// Full poses, one per frame (only `dofs` meaningful).
    frames: Vec<Vec<f64>>,
    report: HandReport,
}

/// The chain of one finger: its four DoFs and the four links whose origins its bones join.
struct FingerChain {
    dofs: [usize; 4],
    /// The joints from `hand_link` down to the fingertip, parent first: the fit only needs
    /// the finger's own kinematics, not the whole body's.
    path: Vec<usize>,
    /// For each of the four links, the index in `path` of the joint it is the child of.
    marks: [usize; 4],
}

fn finger_chains(model: &Model, side: &str, hand_link: usize) -> Result<Vec<FingerChain>, String> {
    let mut out = Vec::with_capacity(5);
    for finger in super::handshape::FINGER_NAMES {
        let (spread, links) = if finger == "thumb" {
            (
                "opposition",
                ["metacarpal_link", "proximal_link", "distal_link", "tip"],
            )
        } else {
            (
                "abduction",
                ["proximal_link", "intermediate_link", "distal_link", "tip"],
            )
        };
        let dof = |part: &str| {
            model
                .dof(&format!("{side}_{finger}_{part}_joint"))
                .map_err(|e| e.to_string())
        };
        let link = |l: &str| {
            model
                .link(&format!("{side}_{finger}_{l}"))
                .map_err(|e| e.to_string())
        };
        let links = [
            link(links[0])?,
            link(links[1])?,
            link(links[2])?,
            link(links[3])?,
        ];
        // Up from the tip to the hand.
        let mut path = Vec::new();
        let mut at = links[3];
        while at != hand_link {
            let j = model.links()[at].parent_joint.ok_or_else(|| {
                format!(
                    "{side}_{finger}_tip is not below {}",
                    model.links()[hand_link].name
                )
            })?;
            path.push(j);
            at = model.joints()[j].parent;
        }
        path.reverse();
        let mark = |l: usize| {
            path.iter()
                .position(|&j| model.joints()[j].child == l)
                .ok_or_else(|| format!("{} is not on the finger's chain", model.links()[l].name))
        };
        out.push(FingerChain {
            dofs: [dof(spread)?, dof("prox")?, dof("inter")?, dof("dist")?],
            marks: [
                mark(links[0])?,
                mark(links[1])?,
                mark(links[2])?,
                mark(links[3])?,
            ],
            path,
        });
    }
    Ok(out)
}

/// Retargets one hand's landmarks onto its side's arm and fingers, frame by frame.
fn retarget_hand(
    model: &Model,
    side: &'static str,
    raw: &[Option<Vec<[f64; 3]>>],
    (s, knuckles): (f64, UnitQuaternion<f64>),
    scale: &Scale,
    opts: &Options,
    rest: &[f64],
) -> Result<HandResult, String> {
    let hand_link = model
        .link(&format!("{side}_hand_link"))
        .map_err(|e| e.to_string())?;
    let fingers = finger_chains(model, side, hand_link)?;
    let anchors = rest_anchors(model, side, rest)?;
    let chain = ik::arm_chain(model, side);
    // Landmarks in body axes with the depth factor applied (file units).
    let body: Vec<Option<Vec<Vector3<f64>>>> = raw
        .iter()
        .map(|f| {
            f.as_ref().map(|p| {
                p.iter()
                    .map(|v| body_axes([v[0], v[1], v[2] * s]))
                    .collect()
            })
        })
        .collect();
    let metres = metres_per_unit(scale, &body);
    let wrists = wrist_offsets(&body, scale, metres);
    let present: Vec<Vector3<f64>> = wrists.iter().flatten().copied().collect();
    let solver = HandSolver {
        model,
        hand_link,
        knuckles,
        fingers: &fingers,
        chain: &chain,
        target: WristTarget::new(side, anchors, &present, scale, opts),
    };
    let (solved, fit) = solver.solve(&body, &wrists, rest)?;
    let mut dofs: Vec<usize> = chain.clone();
    dofs.extend(fingers.iter().flat_map(|c| c.dofs));
    let frames = fill_gaps(&solved, &dofs, rest);
    Ok(HandResult {
        dofs,
        frames,
        report: HandReport {
            side,
            detected: present.len(),
            depth_scale: s,
            bone_error_deg: (fit.bone / fit.bones.max(1) as f64).to_degrees(),
            wrist_error_m: fit.wrist,
            orientation_error_deg: fit.rotation.to_degrees(),
        },
    })
}

/// Our shoulder midpoint and this side's shoulder in the rest pose.
fn rest_anchors(
    model: &Model,
    side: &str,
    rest: &[f64],
) -> Result<(Vector3<f64>, Vector3<f64>), String> {
    let shoulder = |sd: &str| {
        model
            .link(&format!("{sd}_shoulder_flexion_link"))
            .map_err(|e| e.to_string())
    };
    let rest_links = model.link_poses(rest);
    let (rs, ls) = (shoulder("right")?, shoulder("left")?);
    let our_mid = (rest_links[rs].translation.vector + rest_links[ls].translation.vector) / 2.0;
    let our_shoulder = rest_links[if side == "right" { rs } else { ls }]
        .translation
        .vector;
    Ok((our_mid, our_shoulder))
}

/// Metres per unit: shoulders if the file has them, else the hand's size.
fn metres_per_unit(scale: &Scale, body: &[Option<Vec<Vector3<f64>>>]) -> f64 {
    if scale.metres_per_unit > 0.0 {
        scale.metres_per_unit
    } else {
        let palms: Vec<f64> = body
            .iter()
            .flatten()
            .map(|p| (p[9] - p[0]).norm())
            .collect();
        PALM_LENGTH * palms.len() as f64 / palms.iter().sum::<f64>().max(1e-9)
    }
}

/// Wrist positions relative to the shoulder midpoint (m, body axes), sideways and up only.
fn wrist_offsets(
    body: &[Option<Vec<Vector3<f64>>>],
    scale: &Scale,
    metres: f64,
) -> Vec<Option<Vector3<f64>>> {
    body.iter()
        .enumerate()
        .map(|(f, p)| {
            p.as_ref().map(|p| {
                let mid = scale.shoulder_mid[f].unwrap_or_else(Vector3::zeros);
                let rel = (p[0] - Vector3::new(p[0].x, mid.y, mid.z)) * metres;
                Vector3::new(0.0, rel.y, rel.z)
            })
        })
        .collect()
}

/// Where a wrist offset puts our wrist, by the placement in use.
struct WristTarget {
    placement: Placement,
    side: &'static str,
    /// Our shoulder midpoint and this side's shoulder, at rest.
    anchors: (Vector3<f64>, Vector3<f64>),
    forward: Vector3<f64>,
    /// The mean of the detected wrist offsets.
    mean: Vector3<f64>,
}

impl WristTarget {
    /// The target for `side`, given the wrist offsets `present` in the detected frames.
    fn new(
        side: &'static str,
        anchors: (Vector3<f64>, Vector3<f64>),
        present: &[Vector3<f64>],
        scale: &Scale,
        opts: &Options,
    ) -> Self {
        let mean = present.iter().sum::<Vector3<f64>>() / present.len() as f64;
        let forward = Vector3::new(opts.depth, 0.0, 0.0);
        // Shoulders are either in every frame (filled) or in none; without them the recorded
        // position has nothing to be relative to, and the hand is placed as by Neutral.
        let placement = if scale.shoulder_mid.iter().any(Option::is_some) {
            opts.placement
        } else {
            Placement::Neutral
        };
        WristTarget {
            placement,
            side,
            anchors,
            forward,
            mean,
        }
    }

    /// Our wrist's target for the wrist offset `w`.
    fn at(&self, w: &Vector3<f64>) -> Vector3<f64> {
        let (our_mid, our_shoulder) = self.anchors;
        match self.placement {
            Placement::Recorded => our_mid + self.forward + w,
            Placement::Neutral => {
                // In front of the shoulder, a little inward and below it.
                let inward = if self.side == "right" { 1.0 } else { -1.0 } * NEUTRAL_INWARD;
                our_shoulder
                    + self.forward
                    + Vector3::new(0.0, inward, -NEUTRAL_DROP)
                    + (w - self.mean)
            }
        }
    }
}

/// Per frame the solved pose, `None` where the hand was not detected.
type SolvedFrames = Vec<Option<Vec<f64>>>;

/// How well a hand was fitted: summed finger bone error, bones fitted, largest wrist errors.
#[derive(Default)]
struct FitErrors {
    bone: f64,
    bones: usize,
    wrist: f64,
    rotation: f64,
}

/// What one hand's frames are solved with: its finger chains, arm chain and wrist target.
struct HandSolver<'a> {
    model: &'a Model,
    hand_link: usize,
    /// The knuckles' frame in hand_link's.
    knuckles: UnitQuaternion<f64>,
    fingers: &'a [FingerChain],
    chain: &'a [usize],
    target: WristTarget,
}

impl HandSolver<'_> {
    /// Solves fingers then arm in each detected frame, each from the previous frame's pose.
    fn solve(
        &self,
        body: &[Option<Vec<Vector3<f64>>>],
        wrists: &[Option<Vector3<f64>>],
        rest: &[f64],
    ) -> Result<(SolvedFrames, FitErrors), String> {
        let mut q = rest.to_vec();
        let mut last_cost = None;
        let mut last_finger = [None; 5];
        let mut solved: SolvedFrames = vec![None; body.len()];
        let mut fit = FitErrors::default();
        for (f, pts) in body.iter().enumerate() {
            let Some(p) = pts else { continue };
            // The knuckles' frame is `knuckles` in hand_link's: turn it back to hand_link.
            let rotation = hand_rotation(p).ok_or_else(|| {
                format!("frame {f}: the hand's knuckles are degenerate (coincident points)")
            })? * self.knuckles.inverse();
            self.fit_fingers(p, &rotation.inverse(), &mut q, &mut last_finger, &mut fit);
            let goal = IkGoal {
                site: self.hand_link,
                offset: Vector3::zeros(),
                position: self.target.at(wrists[f].as_ref().expect("present")),
                orientation: Some((self.hand_link, rotation)),
            };
            let r = solve_arm(self.model, &mut q, self.chain, &goal, &mut last_cost);
            fit.wrist = fit.wrist.max(r.position_error);
            fit.rotation = fit.rotation.max(r.orientation_error);
            solved[f] = Some(q.clone());
        }
        Ok((solved, fit))
    }

    /// Fits every finger to the landmarks `p` seen in hand_link's frame (`inv` turns them there).
    fn fit_fingers(
        &self,
        p: &[Vector3<f64>],
        inv: &UnitQuaternion<f64>,
        q: &mut [f64],
        last_finger: &mut [Option<f64>; 5],
        fit: &mut FitErrors,
    ) {
        for (chain_k, finger) in self.fingers.iter().enumerate() {
            let wanted: Vec<Vector3<f64>> = FINGER_BONES[chain_k]
                .iter()
                .map(|&(a, b)| {
                    (inv * (p[b] - p[a]))
                        .try_normalize(1e-12)
                        .unwrap_or_default()
                })
                .collect();
            let err = fit_finger(self.model, finger, &wanted, q, &mut last_finger[chain_k]);
            fit.bone += err;
            fit.bones += 3;
        }
    }
}

/// Metres of wrist position that weigh as much as a radian of hand orientation: the
/// orientation is measured, the wrist's depth only assumed.
const ORIENTATION_WEIGHT: f64 = 0.2;
/// A solution this far off (weighted, m), and clearly worse than the previous frame's, is
/// retried from other starting poses.
const RETRY_COST: f64 = 0.02;

/// Places the wrist by inverse kinematics from the current pose (the previous frame's), and
/// from a grid of arm poses on the first frame or when that lands far off and worse than the
/// frame before: the arm's joint limits give the problem local minima. A restart must do
/// clearly better to be taken, so that the arm does not jump between equivalent solutions
/// from frame to frame. `last_cost` carries the previous frame's remaining cost.
fn solve_arm(
    model: &Model,
    q: &mut [f64],
    chain: &[usize],
    goal: &IkGoal,
    last_cost: &mut Option<f64>,
) -> ik::IkResult {
    let opts = IkOptions {
        orientation_weight: ORIENTATION_WEIGHT,
        ..IkOptions::default()
    };
    let cost = |r: &ik::IkResult| {
        r.position_error
            .hypot(ORIENTATION_WEIGHT * r.orientation_error)
    };
    let mut best_q = q.to_vec();
    let mut best = ik::solve(model, &mut best_q, chain, goal, &opts);
    let retry = match *last_cost {
        None => true,
        Some(last) => cost(&best) > RETRY_COST.max(2.0 * last),
    };
    if !retry {
        *last_cost = Some(cost(&best));
        q.copy_from_slice(&best_q);
        return best;
    }
    // Shoulder flexion, rotation, elbow and forearm roll seeds (chain order: shoulder 3,
    // elbow, forearm roll, wrist 2).
    for flexion in [0.5, 1.2] {
        for rotation in [-0.8, 0.0, 0.8] {
            for elbow in [1.0, 2.0] {
                for roll in [-1.0, 0.0, 1.0] {
                    let mut trial = q.to_vec();
                    for (&d, v) in chain
                        .iter()
                        .zip([flexion, 0.0, rotation, elbow, roll, 0.0, 0.0])
                    {
                        trial[d] = model.dofs()[d].clamp(v);
                    }
                    let r = ik::solve(model, &mut trial, chain, goal, &opts);
                    if cost(&r) < 0.8 * cost(&best) {
                        best = r;
                        best_q = trial;
                    }
                }
            }
        }
    }
    *last_cost = Some(cost(&best));
    q.copy_from_slice(&best_q);
    best
}

/// Where [`Placement::Neutral`] puts the mean wrist: this far below the shoulder (m)...
const NEUTRAL_DROP: f64 = 0.08;
/// ... and this far toward the midline (m).
const NEUTRAL_INWARD: f64 = 0.03;

/// A frame from the wrist and knuckles: z from the middle knuckle to the wrist, x toward the
/// index side, y = z × x. On signbot's hand it is `hand_link`'s frame turned by the
/// `knuckles` rotation of [`reference_hand`].
fn hand_rotation(p: &[Vector3<f64>]) -> Option<UnitQuaternion<f64>> {
    let z = (p[0] - p[9]).try_normalize(1e-9)?;
    let across = p[5] - p[17];
    let x = (across - z * z.dot(&across)).try_normalize(1e-9)?;
    let y = z.cross(&x);
    Some(UnitQuaternion::from_rotation_matrix(
        &Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z])),
    ))
}

/// Unit bone directions of a finger chain in the hand frame for pose `q`.
fn finger_directions(model: &Model, chain: &FingerChain, q: &[f64]) -> [Vector3<f64>; 3] {
    let mut pose = nalgebra::Isometry3::identity();
    let mut p = [Vector3::zeros(); 4];
    let mut next = 0;
    for (k, &j) in chain.path.iter().enumerate() {
        let joint = &model.joints()[j];
        pose *= joint.origin;
        if let Some(d) = joint.dof {
            pose *= UnitQuaternion::from_axis_angle(&joint.axis, q[d]);
        }
        if next < 4 && chain.marks[next] == k {
            p[next] = pose.translation.vector;
            next += 1;
        }
    }
    [
        (p[1] - p[0]).normalize(),
        (p[2] - p[1]).normalize(),
        (p[3] - p[2]).normalize(),
    ]
}

/// A finger fitted this far off (mean angle per bone, rad), and clearly worse than in the
/// previous frame, is fitted again from other starting poses: the joint limits give the
/// direction fit local minima (the thumb, whose first bone hangs on two joints, can stick at
/// a limit far from the answer), and a fit started from the previous frame would carry such a
/// minimum into the frames after it.
const FINGER_RETRY: f64 = 0.1;

/// Fits one finger's four joints to the bone directions `wanted` (see [`descend_finger`]) from
/// the current pose (the previous frame's), and again from a grid of poses across the joint
/// ranges on the first frame or when that is left off by more than [`FINGER_RETRY`] and twice
/// the previous frame's error (`last`, updated). A restart is kept only when clearly better,
/// so the fit does not hop between near-equal solutions from frame to frame. Returns the
/// remaining angle (rad) summed over the three bones.
fn fit_finger(
    model: &Model,
    chain: &FingerChain,
    wanted: &[Vector3<f64>],
    q: &mut [f64],
    last: &mut Option<f64>,
) -> f64 {
    let mut best = descend_finger(model, chain, wanted, q);
    let retry = match *last {
        None => true,
        Some(last) => best > (3.0 * FINGER_RETRY).max(2.0 * last),
    };
    if !retry {
        *last = Some(best);
        return best;
    }
    let dofs = model.dofs();
    let at = |d: usize, t: f64| dofs[d].lower + t * (dofs[d].upper - dofs[d].lower);
    let [spread, prox, inter, dist] = chain.dofs;
    let mut best_q: Vec<f64> = chain.dofs.iter().map(|&d| q[d]).collect();
    for s in [0.2, 0.5, 0.8] {
        for p in [0.2, 0.5, 0.8] {
            for bend in [0.2, 0.6] {
                let mut trial = q.to_vec();
                trial[spread] = at(spread, s);
                trial[prox] = at(prox, p);
                trial[inter] = at(inter, bend);
                trial[dist] = at(dist, bend);
                let e = descend_finger(model, chain, wanted, &mut trial);
                if e < 0.8 * best {
                    best = e;
                    best_q = chain.dofs.iter().map(|&d| trial[d]).collect();
                }
            }
        }
    }
    for (&d, v) in chain.dofs.iter().zip(best_q) {
        q[d] = v;
    }
    *last = Some(best);
    best
}

/// Damped Gauss-Newton on one finger's four joints, inside their limits, so that its bone
/// directions match `wanted`; returns the remaining angle (rad) summed over the three bones.
fn descend_finger(
    model: &Model,
    chain: &FingerChain,
    wanted: &[Vector3<f64>],
    q: &mut [f64],
) -> f64 {
    let residual = |q: &[f64]| -> ([f64; 9], f64) {
        let dirs = finger_directions(model, chain, q);
        let mut r = [0.0; 9];
        let mut cost = 0.0;
        for k in 0..3 {
            let e = dirs[k] - wanted[k];
            r[3 * k..3 * k + 3].copy_from_slice(e.as_slice());
            cost += e.norm_squared();
        }
        (r, cost)
    };
    let (mut r, mut cost) = residual(q);
    let mut lambda = 1e-3;
    let h = 1e-6;
    for _ in 0..100 {
        // Numerical Jacobian, 9 × 4.
        let mut jac = nalgebra::SMatrix::<f64, 9, 4>::zeros();
        for (c, &d) in chain.dofs.iter().enumerate() {
            let keep = q[d];
            q[d] = keep + h;
            let (rh, _) = residual(q);
            q[d] = keep;
            for i in 0..9 {
                jac[(i, c)] = (rh[i] - r[i]) / h;
            }
        }
        let rv = nalgebra::SVector::<f64, 9>::from_column_slice(&r);
        let jt = jac.transpose();
        let mut improved = false;
        for _ in 0..6 {
            let a = jt * jac + nalgebra::Matrix4::identity() * lambda;
            let Some(step) = a.cholesky().map(|c| c.solve(&(-(jt * rv)))) else {
                break;
            };
            let mut trial = q.to_vec();
            for (c, &d) in chain.dofs.iter().enumerate() {
                trial[d] = model.dofs()[d].clamp(q[d] + step[c].clamp(-0.5, 0.5));
            }
            let (tr, tc) = residual(&trial);
            if tc < cost {
                let gain = cost - tc;
                for &d in &chain.dofs {
                    q[d] = trial[d];
                }
                (r, cost) = (tr, tc);
                lambda = (lambda * 0.3).max(1e-9);
                improved = gain > 1e-10;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    // Chord length to angle: |a − b| = 2 sin(θ/2) for unit vectors.
    let dirs = finger_directions(model, chain, q);
    (0..3)
        .map(|k| 2.0 * ((dirs[k] - wanted[k]).norm() / 2.0).min(1.0).asin())
        .sum()
}

/// Frames with a solution keep it; the others interpolate each DoF linearly between the
/// nearest solved frames (held at the ends).
fn fill_gaps(solved: &[Option<Vec<f64>>], dofs: &[usize], rest: &[f64]) -> Vec<Vec<f64>> {
    let have: Vec<usize> = (0..solved.len()).filter(|&f| solved[f].is_some()).collect();
    (0..solved.len())
        .map(|f| {
            let mut q = rest.to_vec();
            let value = |i: usize, d: usize| solved[i].as_ref().expect("solved")[d];
            for &d in dofs {
                q[d] = match have.binary_search(&f) {
                    Ok(_) => value(f, d),
                    Err(pos) => match (pos.checked_sub(1).map(|p| have[p]), have.get(pos)) {
                        (Some(a), Some(&b)) => {
                            value(a, d)
                                + (value(b, d) - value(a, d)) * (f - a) as f64 / (b - a) as f64
                        }
                        (Some(a), None) => value(a, d),
                        (None, Some(&b)) => value(b, d),
                        (None, None) => rest[d],
                    },
                };
            }
            q
        })
        .collect()
}

#[cfg(test)]
mod tests {
    //! Synthetic MediaPipe landmarks made from signbot's own forward kinematics, so that the
    //! angles they came from are known.

    use super::*;
    use crate::model::geodesic_angle;
    use crate::motion::handshape::{FINGER_NAMES, HANDSHAPES};
    use crate::motion::pose::{Component, Version};

    /// File units per metre: signbot's 0.35 m shoulders are 200 units apart.
    const UNITS: f64 = 200.0 / SHOULDER_WIDTH;
    /// MediaPipe's hand depth comes unscaled; the synthetic files divide it by this.
    const DEPTH_DIV: f64 = 600.0;
    /// Image point of the body's origin (the model's root).
    const CENTRE: [f64; 2] = [640.0, 900.0];

    /// A tiny deterministic generator (splitmix64), so the tests need no crate.
    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.unit()
        }
    }

    /// The links whose origins MediaPipe's 21 hand points mark, in [`HAND_POINTS`] order.
    fn landmark_links(m: &Model, side: &str) -> Vec<usize> {
        let mut names = vec![format!("{side}_hand_link")];
        for l in ["metacarpal_link", "proximal_link", "distal_link", "tip"] {
            names.push(format!("{side}_thumb_{l}"));
        }
        for f in ["index", "middle", "ring", "little"] {
            for l in ["proximal_link", "intermediate_link", "distal_link", "tip"] {
                names.push(format!("{side}_{f}_{l}"));
            }
        }
        names.iter().map(|n| m.link(n).unwrap()).collect()
    }

    /// Body axes (m) to image axes in file units, the inverse of [`body_axes`] with the hand's
    /// depth divided by `depth_div` and taken relative to `depth_origin` (MediaPipe's hand z is
    /// relative to the wrist).
    fn image(p: &Vector3<f64>, depth_origin: f64, depth_div: f64) -> [f64; 3] {
        [
            CENTRE[0] + UNITS * p.y,
            CENTRE[1] - UNITS * p.z,
            -UNITS * (p.x - depth_origin) / depth_div,
        ]
    }

    /// One frame of a synthetic recording: shoulders (left, right) and each hand's 21 points
    /// in file units; `None` is an undetected part.
    #[derive(Clone, Default)]
    struct Frame {
        shoulders: Option<[[f64; 3]; 2]>,
        right: Option<Vec<[f64; 3]>>,
        left: Option<Vec<[f64; 3]>>,
    }

    /// What MediaPipe would see of signbot in pose `q`, for the hands in `sides`.
    fn observe(m: &Model, q: &[f64], sides: &[&str], depth_div: f64) -> Frame {
        let poses = m.link_poses(q);
        let origin = |name: &str| poses[m.link(name).unwrap()].translation.vector;
        let shoulder = |side: &str| {
            let p = origin(&format!("{side}_shoulder_flexion_link"));
            [CENTRE[0] + UNITS * p.y, CENTRE[1] - UNITS * p.z, 0.0]
        };
        let mut frame = Frame {
            shoulders: Some([shoulder("left"), shoulder("right")]),
            ..Frame::default()
        };
        for &side in sides {
            let links = landmark_links(m, side);
            let wrist_depth = poses[links[0]].translation.vector.x;
            let points = links
                .iter()
                .map(|&l| image(&poses[l].translation.vector, wrist_depth, depth_div))
                .collect();
            match side {
                "right" => frame.right = Some(points),
                _ => frame.left = Some(points),
            }
        }
        frame
    }

    /// A `.pose` file in memory: POSE_LANDMARKS with the shoulders, then both hands.
    fn pose_file(frames: &[Frame], fps: f64) -> PoseFile {
        let component = |name: &str, points: Vec<String>| Component {
            name: name.into(),
            format: "XYZC".into(),
            points,
            limbs: vec![],
            colors: vec![],
        };
        let hand: Vec<String> = HAND_POINTS.iter().map(|s| s.to_string()).collect();
        let components = vec![
            component(
                "POSE_LANDMARKS",
                vec!["LEFT_SHOULDER".into(), "RIGHT_SHOULDER".into()],
            ),
            component("RIGHT_HAND_LANDMARKS", hand.clone()),
            component("LEFT_HAND_LANDMARKS", hand),
        ];
        let points = 2 + 21 + 21;
        let (mut data, mut confidence) = (Vec::new(), Vec::new());
        for f in frames {
            let mut put = |p: Option<&[[f64; 3]]>, n: usize| match p {
                Some(p) => {
                    for v in p {
                        data.extend(v.iter().map(|&x| x as f32));
                        confidence.push(1.0);
                    }
                }
                None => {
                    data.extend(std::iter::repeat_n(0.0, 3 * n));
                    confidence.extend(std::iter::repeat_n(0.0, n));
                }
            };
            put(f.shoulders.as_ref().map(|s| &s[..]), 2);
            put(f.right.as_deref(), 21);
            put(f.left.as_deref(), 21);
        }
        PoseFile {
            version: Version::V0_2,
            width: 1280,
            height: 720,
            depth: 0,
            components,
            fps,
            frames: frames.len(),
            people: 1,
            points,
            dims: 3,
            data,
            confidence,
        }
    }

    fn set(m: &Model, q: &mut [f64], name: &str, v: f64) {
        let d = m.dof(name).unwrap();
        q[d] = m.dofs()[d].clamp(v);
    }

    /// An arm pose with the hand in front of the chest.
    fn arm_pose(m: &Model, side: &str, q: &mut [f64], k: usize) {
        let poses = [
            [0.9, 0.15, 0.3, 1.3, 0.4, 0.2, -0.1],
            [1.3, 0.4, -0.2, 1.6, -0.6, -0.4, 0.2],
            [0.6, 0.0, 0.6, 1.9, 1.0, 0.5, -0.3],
        ];
        for (j, v) in [
            "shoulder_flexion_joint",
            "shoulder_abduction_joint",
            "shoulder_rotation_joint",
            "elbow_joint",
            "forearm_roll_joint",
            "wrist_flexion_joint",
            "wrist_deviation_joint",
        ]
        .iter()
        .zip(poses[k % poses.len()])
        {
            set(m, q, &format!("{side}_{j}"), v);
        }
    }

    /// The 20 finger DoFs of a side, in handshape order (per finger: spread, prox, inter, dist).
    fn finger_dofs(m: &Model, side: &str) -> Vec<usize> {
        FINGER_NAMES
            .iter()
            .flat_map(|f| {
                let spread = if *f == "thumb" {
                    "opposition"
                } else {
                    "abduction"
                };
                [spread, "prox", "inter", "dist"]
                    .map(|p| m.dof(&format!("{side}_{f}_{p}_joint")).unwrap())
            })
            .collect()
    }

    /// Hand poses: every authored handshape, then random angles inside the limits.
    fn hand_poses(m: &Model, side: &str, random: usize) -> Vec<Vec<f64>> {
        let mut out = Vec::new();
        for h in &HANDSHAPES {
            let mut q = rest_pose(m);
            h.apply(m, side, &mut q);
            out.push(q);
        }
        let mut rng = Rng(7);
        for _ in 0..random {
            let mut q = rest_pose(m);
            for d in finger_dofs(m, side) {
                q[d] = rng.range(m.dofs()[d].lower, m.dofs()[d].upper);
            }
            out.push(q);
        }
        out
    }

    /// Where [`Placement::Recorded`] must put the wrist `depth` in front of the shoulders to
    /// reproduce pose `q`: the wrist's forward distance from the shoulder midpoint.
    fn depth_of(m: &Model, q: &[f64], side: &str) -> f64 {
        let poses = m.link_poses(q);
        let o = |n: &str| poses[m.link(n).unwrap()].translation.vector;
        let mid = (o("right_shoulder_flexion_link") + o("left_shoulder_flexion_link")) / 2.0;
        o(&format!("{side}_hand_link")).x - mid.x
    }

    fn opts(depth: f64) -> Options {
        Options {
            smooth: 0.0,
            depth,
            ..Options::default()
        }
    }

    /// The three bone directions of each finger in the hand frame, from the landmark links.
    fn bone_directions(m: &Model, q: &[f64], side: &str) -> Vec<Vector3<f64>> {
        let poses = m.link_poses(q);
        let links = landmark_links(m, side);
        let inv = poses[links[0]].inverse();
        let p: Vec<Vector3<f64>> = links
            .iter()
            .map(|&l| {
                inv.transform_point(&poses[l].translation.vector.into())
                    .coords
            })
            .collect();
        (0..5)
            .flat_map(|f| {
                let base = 1 + 4 * f;
                (0..3).map(move |k| base + k)
            })
            .map(|i| (p[i + 1] - p[i]).normalize())
            .collect()
    }

    /// How much finger DoF `k` (of [`finger_dofs`]) moves its finger's bone directions per
    /// radian at pose `q`: 0 where the landmarks cannot tell its value.
    fn observability(m: &Model, q: &[f64], side: &str, k: usize) -> f64 {
        let d = finger_dofs(m, side)[k];
        let h = 1e-5;
        let mut q2 = q.to_vec();
        q2[d] += h;
        let (a, b) = (bone_directions(m, q, side), bone_directions(m, &q2, side));
        let f = k / 4;
        (3 * f..3 * f + 3)
            .map(|i| (b[i] - a[i]).norm_squared())
            .sum::<f64>()
            .sqrt()
            / h
    }

    /// How well an imported clip reproduces the hand poses it was made from.
    #[derive(Debug, Default)]
    struct Recovery {
        /// Largest error per finger DoF (rad) over the frames where it is observable.
        joint: Vec<f64>,
        /// Largest hand orientation error (rad).
        orientation: f64,
        /// Largest wrist position error (m).
        wrist: f64,
        /// Largest fingertip position error in the hand frame (m).
        tip: f64,
    }

    fn recovery(
        m: &Model,
        side: &str,
        original: &[Vec<f64>],
        clip: &Clip,
        min_obs: f64,
    ) -> Recovery {
        assert_eq!(clip.frames.len(), original.len());
        let hand = m.link(&format!("{side}_hand_link")).unwrap();
        let tips: Vec<usize> = FINGER_NAMES
            .iter()
            .map(|f| m.link(&format!("{side}_{f}_tip")).unwrap())
            .collect();
        let dofs = finger_dofs(m, side);
        let mut r = Recovery {
            joint: vec![0.0; 20],
            ..Recovery::default()
        };
        for (q0, q1) in original.iter().zip(&clip.frames) {
            let (a, b) = (m.link_poses(q0), m.link_poses(q1));
            r.orientation = r
                .orientation
                .max(geodesic_angle(&a[hand].rotation, &b[hand].rotation));
            r.wrist = r
                .wrist
                .max((a[hand].translation.vector - b[hand].translation.vector).norm());
            for &t in &tips {
                let ta = a[hand].inverse_transform_point(&a[t].translation.vector.into());
                let tb = b[hand].inverse_transform_point(&b[t].translation.vector.into());
                r.tip = r.tip.max((ta - tb).norm());
            }
            for (k, &d) in dofs.iter().enumerate() {
                if observability(m, q0, side, k) >= min_obs {
                    r.joint[k] = r.joint[k].max((q0[d] - q1[d]).abs());
                }
            }
        }
        r
    }

    /// Hand poses (handshapes and random ones) on arm pose `arm`, the frames MediaPipe would
    /// see of them, and the depth that puts the wrist back where it was.
    fn scene(m: &Model, side: &str, arm: usize, random: usize) -> (Vec<Vec<f64>>, Vec<Frame>, f64) {
        let poses: Vec<Vec<f64>> = hand_poses(m, side, random)
            .into_iter()
            .map(|mut q| {
                arm_pose(m, side, &mut q, arm);
                q
            })
            .collect();
        let frames = poses
            .iter()
            .map(|q| observe(m, q, &[side], DEPTH_DIV))
            .collect();
        let depth = depth_of(m, &poses[0], side);
        (poses, frames, depth)
    }

    #[test]
    fn round_trip_recovers_depth_fingers_orientation_and_tips() {
        let m = std::sync::Arc::new(Model::signbot());
        for side in ["right", "left"] {
            for arm in 0..3 {
                // Every handshape of the library, then 40 random hands, each frame far from
                // the one before.
                let (poses, frames, depth) = scene(&m, side, arm, 40);
                let (clip, report) = import(
                    &m,
                    &pose_file(&frames, 25.0),
                    "synthetic",
                    "rt",
                    &opts(depth),
                )
                .unwrap();
                let h = &report.hands[0];
                assert_eq!(
                    (report.hands.len(), h.side, h.detected),
                    (1, side, HANDSHAPES.len() + 40)
                );
                // Exact landmarks: the fit is limited only by the solvers' tolerances.
                // Measured: factor within 3e-7 (relative) of 600, finger joints within
                // 0.0004°, hand orientation within 1e-4°, wrist and tips within 0.001 mm.
                // Bounds 10 to 30 times those. Every joint counts, even the few that move
                // their bones by only 0.12 to 0.2 rad per rad here: without noise weak
                // observability costs nothing (the noisy test below shows what it costs).
                assert!(
                    (h.depth_scale / DEPTH_DIV - 1.0).abs() < 1e-5,
                    "{side} arm {arm}: depth factor {}",
                    h.depth_scale
                );
                let r = recovery(&m, side, &poses, &clip, 0.0);
                let worst = r.joint.iter().cloned().fold(0.0, f64::max);
                assert!(
                    worst.to_degrees() < 0.01,
                    "{side} arm {arm}: a finger joint {:.4}° off: {:?}",
                    worst.to_degrees(),
                    r
                );
                assert!(r.orientation.to_degrees() < 1e-3, "{side} arm {arm}: {r:?}");
                assert!(r.wrist < 1e-5 && r.tip < 1e-5, "{side} arm {arm}: {r:?}");
            }
        }
    }

    #[test]
    fn noisy_landmarks_still_give_the_hand() {
        // Uniform noise of ±0.5 file units (±0.9 mm) on every coordinate, z before MediaPipe's
        // scaling: what each joint's error grows to says how observable it is. Measured over
        // 213 frames: factor within 0.2% of 600; joints that move their bones by at least 0.5
        // rad per rad within 10.5° (flexions of the short distal bones worst), orientation
        // within 2.0°, tips within 3.7 mm, mean bone error 1.3°. Bounds 1.5× those.
        let m = std::sync::Arc::new(Model::signbot());
        let (poses, mut frames, depth) = scene(&m, "right", 0, 200);
        let mut rng = Rng(11);
        for p in frames.iter_mut().flat_map(|f| f.right.iter_mut().flatten()) {
            p[0] += rng.range(-0.5, 0.5);
            p[1] += rng.range(-0.5, 0.5);
            p[2] += rng.range(-0.5, 0.5) / DEPTH_DIV;
        }
        let (clip, report) = import(
            &m,
            &pose_file(&frames, 25.0),
            "synthetic",
            "noisy",
            &opts(depth),
        )
        .unwrap();
        let h = &report.hands[0];
        assert!((h.depth_scale / DEPTH_DIV - 1.0).abs() < 0.005, "{h:?}");
        assert!(h.bone_error_deg < 2.0, "{h:?}");
        let r = recovery(&m, "right", &poses, &clip, 0.5);
        let worst = r.joint.iter().cloned().fold(0.0, f64::max);
        assert!(worst.to_degrees() < 16.0, "{r:?}");
        assert!(r.orientation.to_degrees() < 3.0 && r.tip < 0.0055, "{r:?}");
        // Joints the landmarks barely see (abduction of a finger bent near 90°, opposition of
        // a thumb held nearly straight) go far wider: measured up to 23° and 120°.
        let all = recovery(&m, "right", &poses, &clip, 0.0);
        eprintln!(
            "every joint, observable or not (°): {:.1?}",
            all.joint.iter().map(|j| j.to_degrees()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn an_unobservable_abduction_keeps_the_previous_value_and_the_tips() {
        // A finger bent exactly 90° at the knuckle and straight beyond points along the
        // abduction axis: its abduction moves no landmark. The fit keeps the previous frame's
        // value (no jump), and the fingertip still lands where it was.
        let m = std::sync::Arc::new(Model::signbot());
        let mut before = rest_pose(&m);
        arm_pose(&m, "right", &mut before, 0);
        set(&m, &mut before, "right_index_abduction_joint", -0.2);
        let mut bent = before.clone();
        set(&m, &mut bent, "right_index_abduction_joint", 0.3);
        set(
            &m,
            &mut bent,
            "right_index_prox_joint",
            std::f64::consts::FRAC_PI_2,
        );
        set(&m, &mut bent, "right_index_inter_joint", 0.0);
        set(&m, &mut bent, "right_index_dist_joint", 0.0);
        let abduction = finger_dofs(&m, "right")[4];
        assert_eq!(m.dofs()[abduction].name, "right_index_abduction_joint");
        assert!(observability(&m, &bent, "right", 4) < 1e-6);
        let poses = vec![before.clone(), bent.clone()];
        let frames: Vec<Frame> = poses
            .iter()
            .map(|q| observe(&m, q, &["right"], DEPTH_DIV))
            .collect();
        let depth = depth_of(&m, &before, "right");
        let (clip, _) = import(
            &m,
            &pose_file(&frames, 25.0),
            "synthetic",
            "bent",
            &opts(depth),
        )
        .unwrap();
        assert!(
            (clip.frames[0][abduction] + 0.2).abs() < 1e-3,
            "{}",
            clip.frames[0][abduction]
        );
        assert!(
            (clip.frames[1][abduction] + 0.2).abs() < 1e-3,
            "{}",
            clip.frames[1][abduction]
        );
        let r = recovery(&m, "right", &poses, &clip, 0.2);
        assert!(r.tip < 1e-4, "{r:?}");
    }

    /// The arm and finger DoFs of a side.
    fn hand_dofs(m: &Model, side: &str) -> Vec<usize> {
        let mut d = ik::arm_chain(m, side);
        d.extend(finger_dofs(m, side));
        d
    }

    #[test]
    fn missing_frames_are_interpolated_inside_and_held_at_the_ends() {
        let m = std::sync::Arc::new(Model::signbot());
        let (_, seen, depth) = scene(&m, "right", 0, 0);
        // Detected in frames 1, 4 and 5 only (handshapes 1, 5 and A on one arm).
        let mut frames = vec![Frame::default(); 8];
        for (f, k) in [(1, 0), (4, 1), (5, 2)] {
            frames[f] = seen[k].clone();
        }
        for f in &mut frames {
            f.shoulders = seen[0].shoulders;
        }
        let (clip, report) = import(
            &m,
            &pose_file(&frames, 25.0),
            "synthetic",
            "gaps",
            &opts(depth),
        )
        .unwrap();
        assert_eq!(report.hands[0].detected, 3);
        let q = &clip.frames;
        let mut moved = 0;
        for d in hand_dofs(&m, "right") {
            let name = &m.dofs()[d].name;
            // Each value is rounded to 1e-6.
            let near = |a: f64, b: f64| (a - b).abs() <= 2e-6;
            for (f, t) in [(2, 1.0 / 3.0), (3, 2.0 / 3.0)] {
                let want = q[1][d] + (q[4][d] - q[1][d]) * t;
                assert!(
                    near(q[f][d], want),
                    "{name} frame {f}: {} not {want}",
                    q[f][d]
                );
            }
            assert!(near(q[0][d], q[1][d]), "{name}: frame 0 not held");
            assert!(
                near(q[6][d], q[5][d]) && near(q[7][d], q[5][d]),
                "{name}: end not held"
            );
            moved += usize::from((q[4][d] - q[1][d]).abs() > 0.1);
        }
        // The check means something only if the neighbours differ.
        assert!(moved >= 8, "{moved}");
        // The hand not in the file and the torso hold the rest pose.
        let rest = rest_pose(&m);
        let right = hand_dofs(&m, "right");
        for f in q {
            for d in (0..m.ndofs()).filter(|d| !right.contains(d)) {
                assert!((f[d] - rest[d]).abs() < 1e-6, "{}", m.dofs()[d].name);
            }
        }
    }

    /// One hand pose seen with its whole hand shifted in the image by `offsets` (m, body y
    /// and z), as if the arm moved it.
    fn shifted(m: &Model, q: &[f64], offsets: &[[f64; 2]]) -> Vec<Frame> {
        let frame = observe(m, q, &["right"], DEPTH_DIV);
        offsets
            .iter()
            .map(|o| {
                let mut f = frame.clone();
                for p in f.right.iter_mut().flatten() {
                    p[0] += o[0] * UNITS;
                    p[1] -= o[1] * UNITS;
                }
                f
            })
            .collect()
    }

    /// The world position of the hand_link origin per frame.
    fn wrists(m: &Model, clip: &Clip) -> Vec<Vector3<f64>> {
        let hand = m.link("right_hand_link").unwrap();
        clip.frames
            .iter()
            .map(|q| m.link_poses(q)[hand].translation.vector)
            .collect()
    }

    #[test]
    fn neutral_placement_moves_the_mean_wrist_in_front_of_the_shoulder() {
        let m = std::sync::Arc::new(Model::signbot());
        let mut q = rest_pose(&m);
        arm_pose(&m, "right", &mut q, 0);
        // Recorded far to the signer's left and high, with a small L-shaped movement.
        let path: Vec<[f64; 2]> = (0..10)
            .map(|k| {
                let t = k as f64 * 0.01;
                if k < 5 {
                    [0.25 + t, 0.15]
                } else {
                    [0.29, 0.15 - (t - 0.04)]
                }
            })
            .collect();
        let frames = shifted(&m, &q, &path);
        let o = Options {
            placement: Placement::Neutral,
            ..opts(0.3)
        };
        let (clip, report) =
            import(&m, &pose_file(&frames, 25.0), "synthetic", "neutral", &o).unwrap();
        let w = wrists(&m, &clip);
        let mean = w.iter().sum::<Vector3<f64>>() / w.len() as f64;
        let rest = m.link_poses(&rest_pose(&m));
        let shoulder = rest[m.link("right_shoulder_flexion_link").unwrap()]
            .translation
            .vector;
        // Documented: depth in front, NEUTRAL_INWARD toward the midline, NEUTRAL_DROP below.
        let want = shoulder + Vector3::new(0.3, NEUTRAL_INWARD, -NEUTRAL_DROP);
        assert!((mean - want).norm() < 1e-3, "mean wrist {mean} not {want}");
        assert!(report.hands[0].wrist_error_m < 1e-3, "{report:?}");
        // The movement around the mean is the recorded one.
        let path_mean = path
            .iter()
            .fold([0.0; 2], |a, p| [a[0] + p[0] / 10.0, a[1] + p[1] / 10.0]);
        for (p, w) in path.iter().zip(&w) {
            let got = w - mean;
            let want = Vector3::new(0.0, p[0] - path_mean[0], p[1] - path_mean[1]);
            assert!((got - want).norm() < 1e-3, "{got} not {want}");
        }
    }

    #[test]
    fn trim_cuts_a_fast_approach_and_departure_and_keeps_a_slow_movement() {
        let m = std::sync::Arc::new(Model::signbot());
        let mut q = rest_pose(&m);
        arm_pose(&m, "right", &mut q, 0);
        // 25 fps: 10 frames rising 5 cm a frame (1.25 m/s), 20 frames of a 2 cm circle (0.16
        // m/s, under the 0.4 m/s that counts as still), 10 frames dropping 5 cm a frame.
        let circle = |k: usize| {
            let a = std::f64::consts::TAU * k as f64 / 20.0;
            [0.02 * a.sin(), 0.02 * (1.0 - a.cos())]
        };
        let mut path = Vec::new();
        for k in 0..10 {
            path.push([0.0, -0.05 * (10 - k) as f64]);
        }
        for k in 0..20 {
            path.push(circle(k));
        }
        let last = circle(19);
        for k in 1..=10 {
            path.push([last[0], last[1] - 0.05 * k as f64]);
        }
        let frames = shifted(&m, &q, &path);
        let o = Options {
            trim: true,
            placement: Placement::Neutral,
            ..opts(0.3)
        };
        let (clip, report) =
            import(&m, &pose_file(&frames, 25.0), "synthetic", "trim", &o).unwrap();
        assert_eq!(report.trimmed, (10, 10));
        assert_eq!((clip.frames.len(), report.frames), (20, 20));
        // What is kept is the circle, frame for frame.
        let w = wrists(&m, &clip);
        let mean = w.iter().sum::<Vector3<f64>>() / 20.0;
        let centre = (0..20).fold([0.0; 2], |a, k| {
            let c = circle(k);
            [a[0] + c[0] / 20.0, a[1] + c[1] / 20.0]
        });
        for (k, w) in w.iter().enumerate() {
            let c = circle(k);
            let want = Vector3::new(0.0, c[0] - centre[0], c[1] - centre[1]);
            assert!(
                (w - mean - want).norm() < 1e-3,
                "frame {k}: {} not {want}",
                w - mean
            );
        }
        // Without trim every frame stays.
        let (clip, report) = import(
            &m,
            &pose_file(&frames, 25.0),
            "synthetic",
            "trim",
            &Options { trim: false, ..o },
        )
        .unwrap();
        assert_eq!((clip.frames.len(), report.trimmed), (40, (0, 0)));
    }

    #[test]
    fn frames_without_shoulders_keep_the_wrist_in_place() {
        // The shoulders go undetected in the middle frames while the hand stays put: the
        // wrist's position relative to the body must not jump.
        let m = std::sync::Arc::new(Model::signbot());
        let mut q = rest_pose(&m);
        arm_pose(&m, "right", &mut q, 0);
        let mut frames = shifted(&m, &q, &[[0.0, 0.0]; 6]);
        for f in &mut frames[2..4] {
            f.shoulders = None;
        }
        let depth = depth_of(&m, &q, "right");
        let (clip, _) = import(
            &m,
            &pose_file(&frames, 25.0),
            "synthetic",
            "shoulders",
            &opts(depth),
        )
        .unwrap();
        let r = recovery(&m, "right", &vec![q.clone(); 6], &clip, 0.2);
        assert!(r.wrist < 1e-3, "{r:?}");
    }

    #[test]
    fn a_file_without_shoulders_is_placed_as_neutral() {
        // Scale from the palm, position from the neutral place: without shoulders the
        // recorded position has no reference (it would be relative to the image corner).
        let m = std::sync::Arc::new(Model::signbot());
        let mut q = rest_pose(&m);
        arm_pose(&m, "right", &mut q, 0);
        let path: Vec<[f64; 2]> = (0..6).map(|k| [0.01 * k as f64, 0.0]).collect();
        let mut frames = shifted(&m, &q, &path);
        for f in &mut frames {
            f.shoulders = None;
        }
        let mut pose = pose_file(&frames, 25.0);
        // Drop POSE_LANDMARKS altogether (its points come first).
        pose.components.remove(0);
        pose.points -= 2;
        let per = |v: &Vec<f32>, dims: usize| -> Vec<f32> {
            v.chunks(44 * dims)
                .flat_map(|c| c[2 * dims..].to_vec())
                .collect()
        };
        (pose.data, pose.confidence) = (per(&pose.data, 3), per(&pose.confidence, 1));
        let (clip, report) = import(&m, &pose, "synthetic", "noshoulders", &opts(0.3)).unwrap();
        assert!(report.hands[0].wrist_error_m < 1e-3, "{report:?}");
        let w = wrists(&m, &clip);
        let mean = w.iter().sum::<Vector3<f64>>() / w.len() as f64;
        let rest = m.link_poses(&rest_pose(&m));
        let shoulder = rest[m.link("right_shoulder_flexion_link").unwrap()]
            .translation
            .vector;
        let want = shoulder + Vector3::new(0.3, NEUTRAL_INWARD, -NEUTRAL_DROP);
        assert!((mean - want).norm() < 1e-3, "mean wrist {mean} not {want}");
        // The palm gives the scale: 5 cm of movement stays 5 cm.
        assert!(
            ((w[5] - w[0]).norm() - 0.05).abs() < 1e-3,
            "{}",
            (w[5] - w[0]).norm()
        );
        let r = recovery(&m, "right", &vec![q.clone(); 6], &clip, 0.2);
        assert!(r.orientation.to_degrees() < 0.1 && r.tip < 1e-4, "{r:?}");
    }

    /// A small valid file: the right hand in three frames, the left never detected.
    fn valid(m: &Model) -> PoseFile {
        let (_, frames, _) = scene(m, "right", 0, 0);
        pose_file(&frames[..3], 25.0)
    }

    /// The error importing `pose` with `opts`, as text.
    fn error(pose: &PoseFile, opts: &Options) -> String {
        let m = std::sync::Arc::new(Model::signbot());
        match import(&m, pose, "bad.pose", "bad", opts) {
            Ok(_) => panic!("imported"),
            Err(e) => e.to_string(),
        }
    }

    fn starts(msg: &str, prefix: &str) {
        assert!(
            msg.starts_with(prefix),
            "{msg}\n  does not start with {prefix}"
        );
    }

    #[test]
    fn empty_files_are_refused_naming_the_field() {
        let m = std::sync::Arc::new(Model::signbot());
        let mut p = valid(&m);
        (p.people, p.data, p.confidence) = (0, vec![], vec![]);
        starts(
            &error(&p, &Options::default()),
            "bad.pose: people: the file holds no people",
        );
        let mut p = valid(&m);
        (p.frames, p.data, p.confidence) = (0, vec![], vec![]);
        starts(
            &error(&p, &Options::default()),
            "bad.pose: frames: the file holds no frames",
        );
        let o = Options {
            person: 1,
            ..Options::default()
        };
        starts(
            &error(&valid(&m), &o),
            "bad.pose: people: person 1 asked for, the file holds 1",
        );
    }

    #[test]
    fn points_without_depth_are_refused() {
        let m = std::sync::Arc::new(Model::signbot());
        // Every component XYC: two coordinates a point.
        let mut p = valid(&m);
        for c in &mut p.components {
            c.format = "XYC".into();
        }
        p.dims = 2;
        p.data = p.data.chunks(3).flat_map(|v| [v[0], v[1]]).collect();
        starts(
            &error(&p, &Options::default()),
            "bad.pose: RIGHT_HAND_LANDMARKS.format: XYC",
        );
        // Only the hands XYC (the file's points still have a z slot, all zero).
        let mut p = valid(&m);
        for c in &mut p.components[1..] {
            c.format = "XYC".into();
        }
        let msg = error(&p, &Options::default());
        starts(&msg, "bad.pose: RIGHT_HAND_LANDMARKS.format: XYC");
        assert!(msg.contains("x, y and z"), "{msg}");
    }

    #[test]
    fn missing_hands_are_refused_naming_the_component() {
        let m = std::sync::Arc::new(Model::signbot());
        // The left hand never detected, asked for.
        for hands in [Hands::Left, Hands::Both] {
            let msg = error(
                &valid(&m),
                &Options {
                    hands,
                    ..Options::default()
                },
            );
            starts(
                &msg,
                "bad.pose: LEFT_HAND_LANDMARKS: the left hand is never detected: all-zero",
            );
        }
        // Neither hand ever detected.
        let mut p = valid(&m);
        for c in p.confidence.chunks_mut(44) {
            c[2..].fill(0.0);
        }
        let msg = error(&p, &Options::default());
        starts(&msg, "bad.pose: hands: no hand is ever detected");
        assert!(msg.contains("all-zero"), "{msg}");
        // No hand components at all: say so, not that they are all-zero.
        let mut p = valid(&m);
        p.components.truncate(1);
        p.points = 2;
        p.data = p
            .data
            .chunks(44 * 3)
            .flat_map(|c| c[..6].to_vec())
            .collect();
        p.confidence = p
            .confidence
            .chunks(44)
            .flat_map(|c| c[..2].to_vec())
            .collect();
        let msg = error(&p, &Options::default());
        starts(
            &msg,
            "bad.pose: hands: the file has neither RIGHT_HAND_LANDMARKS nor LEFT_HAND_LANDMARKS",
        );
        assert!(msg.contains("POSE_LANDMARKS"), "{msg}");
        let msg = error(
            &p,
            &Options {
                hands: Hands::Right,
                ..Options::default()
            },
        );
        starts(
            &msg,
            "bad.pose: RIGHT_HAND_LANDMARKS: missing from the file's components",
        );
        // A hand component without one of MediaPipe's points.
        let mut p = valid(&m);
        p.components[1].points[20] = "PINKY_END".into();
        let msg = error(&p, &Options::default());
        starts(
            &msg,
            "bad.pose: RIGHT_HAND_LANDMARKS: has no point PINKY_TIP",
        );
    }

    #[test]
    fn options_out_of_range_are_refused() {
        let m = std::sync::Arc::new(Model::signbot());
        let p = valid(&m);
        for fps in [0.0, -25.0, f64::NAN, f64::INFINITY, 1e6] {
            let o = Options {
                fps: Some(fps),
                ..Options::default()
            };
            starts(
                &error(&p, &o),
                &format!("bad.pose: fps: {fps} is not a frame rate"),
            );
        }
        // A file whose own rate is 0 needs --fps.
        let mut zero = p.clone();
        zero.fps = 0.0;
        let msg = error(&zero, &Options::default());
        starts(
            &msg,
            "bad.pose: fps: 0 is not a frame rate (give one with --fps)",
        );
        assert!(import(
            &m,
            &zero,
            "z",
            "z",
            &Options {
                fps: Some(30.0),
                ..Options::default()
            }
        )
        .is_ok());
        for depth in [0.0, 0.049, 0.61, f64::NAN, -0.3] {
            let o = Options {
                depth,
                ..Options::default()
            };
            starts(
                &error(&p, &o),
                &format!("bad.pose: depth: {depth} m is not between 0.05 and 0.6"),
            );
        }
        for smooth in [-1.0, f64::NAN, 21.0, 1e12] {
            let o = Options {
                smooth,
                ..Options::default()
            };
            starts(
                &error(&p, &o),
                &format!("bad.pose: smooth: {smooth} frames is not between 0 and 20"),
            );
        }
    }

    #[test]
    fn damaged_points_are_skipped_or_refused_without_panicking() {
        let m = std::sync::Arc::new(Model::signbot());
        // A NaN coordinate in the middle frame: that frame counts as undetected.
        let mut p = valid(&m);
        let at = (44 + 2 + 8) * 3;
        p.data[at] = f32::NAN;
        let (clip, report) = import(&m, &p, "nan.pose", "nan", &Options::default()).unwrap();
        assert_eq!(report.hands[0].detected, 2);
        assert!(clip.frames.iter().flatten().all(|v| v.is_finite()));
        // Coordinates at f32's extremes, away from the shoulders: dropped as implausible.
        let mut p = valid(&m);
        for v in &mut p.data[(44 + 2) * 3..(44 + 23) * 3] {
            *v = f32::MAX;
        }
        let (_, report) = import(&m, &p, "huge.pose", "huge", &Options::default()).unwrap();
        assert_eq!(report.hands[0].detected, 2);
        // The middle frame's hand blown up tenfold about its wrist (as in two gss files of
        // spoken-to-signed): a hand longer than the shoulders are wide is no hand, and the
        // frame is filled from its neighbours.
        let mut p = valid(&m);
        let hand = (44 + 2) * 3..(44 + 23) * 3;
        let wrist: Vec<f32> = p.data[hand.start..hand.start + 3].to_vec();
        for v in p.data[hand].chunks_mut(3) {
            for (x, w) in v.iter_mut().zip(&wrist) {
                *x = w + 10.0 * (*x - w);
            }
        }
        let (clip, report) = import(&m, &p, "big.pose", "big", &opts(0.3)).unwrap();
        assert_eq!(report.hands[0].detected, 2);
        let q = &clip.frames;
        for d in hand_dofs(&m, "right") {
            let mid = (q[0][d] + q[2][d]) / 2.0;
            assert!((q[1][d] - mid).abs() < 2e-6, "{}", m.dofs()[d].name);
        }
        // Every point of the hand in one place (detected): the knuckles give no frame.
        let mut p = valid(&m);
        let wrist: Vec<f32> = p.data[(44 + 2) * 3..(44 + 2) * 3 + 3].to_vec();
        for v in p.data[(44 + 2) * 3..(44 + 23) * 3].chunks_mut(3) {
            v.copy_from_slice(&wrist);
        }
        let msg = error(&p, &Options::default());
        starts(
            &msg,
            "bad.pose: RIGHT_HAND_LANDMARKS: frame 1: the hand's knuckles are degenerate",
        );
    }

    #[test]
    fn the_depth_fit_measures_every_bone_of_mediapipes_hand() {
        // MediaPipe's HAND_CONNECTIONS (mediapipe/python/solutions/hands_connections.py):
        // palm, then thumb, index, middle, ring and pinky.
        let mut want = vec![(0, 1), (0, 5), (9, 13), (13, 17), (5, 9), (0, 17)];
        for base in [1, 5, 9, 13, 17] {
            want.extend([(base, base + 1), (base + 1, base + 2), (base + 2, base + 3)]);
        }
        want.sort();
        let mut have = ALL_BONES.to_vec();
        have.sort();
        assert_eq!(have, want);
        // And the fingers' bones are among them.
        for bone in FINGER_BONES.iter().flatten() {
            assert!(ALL_BONES.contains(bone), "{bone:?}");
        }
    }
}
