//! Import of MediaPipe Holistic keypoints (read from `.pose` files by [`super::pose`]) into a
//! clip: real signers' hands retargeted onto signbot's body.
//!
//! Per frame and hand, the 21 hand landmarks become joint angles in three steps:
//!
//! - **Hand frame.** Image axes (x right, y down, z away from the camera) become body axes
//!   (x forward, y to the signer's left, z up) for a signer facing the camera. MediaPipe's
//!   hand depth is relative and left unscaled by the packagers of these files, so one depth
//!   factor per clip and hand is found that keeps the 20 bone lengths most constant over the
//!   clip. The wrist, index and little-finger knuckles then give the hand's orientation: z
//!   from the middle knuckle to the wrist, x toward the index (thumb) side, y = z × x, which is
//!   exactly the frame of signbot's `hand_link`.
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
//!   shoulder height and keeps the motion around it (so J and Z keep their paths).
//!
//! Frames where a hand was not detected (confidence 0) or lies implausibly far from the body
//! are filled by linear interpolation in joint space, held at the ends; a zero-phase Gaussian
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

/// Every bone of the hand, for the depth fit.
const ALL_BONES: [(usize, usize); 20] = [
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

/// Where the wrist goes (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placement {
    /// The signer's wrist position relative to the shoulders.
    Recorded,
    /// The clip's mean wrist position in front of the shoulder at shoulder height.
    Neutral,
}

/// Import settings.
#[derive(Clone, Debug)]
pub struct Options {
    /// Hands to import.
    pub hands: Hands,
    /// Frame rate; `None` takes the file's.
    pub fps: Option<f64>,
    /// Gaussian smoothing in frames (0: none).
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
    let bad = |place: &str, problem: String| MotionError::Bad {
        path: origin.into(),
        place: place.into(),
        problem,
    };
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
    if pose.dims < 3 {
        return Err(bad(
            "header",
            format!(
                "points have {} coordinates; hands need x, y and z",
                pose.dims
            ),
        ));
    }
    let sides: &[&'static str] = match opts.hands {
        Hands::Right => &["right"],
        Hands::Left => &["left"],
        Hands::Auto | Hands::Both => &["right", "left"],
    };
    let scale = scale(pose, opts.person);
    // The hands with data, as (side, component, landmarks per frame).
    let mut found = Vec::new();
    for &side in sides {
        let component = format!("{}_HAND_LANDMARKS", side.to_uppercase());
        let Some(points) = hand_points(pose, &component) else {
            if opts.hands == Hands::Auto {
                continue;
            }
            return Err(bad(
                &component,
                "missing from the file's components (all 21 MediaPipe hand points are needed)"
                    .into(),
            ));
        };
        let raw = hand_frames(pose, opts.person, &points, &scale);
        if raw.iter().all(|f| f.is_none()) {
            if opts.hands == Hands::Auto {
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
        let depth = depth_scale(
            &raw,
            &reference_bones(model, side).map_err(|p| bad(&component, p))?,
        );
        found.push((side, component, raw, depth));
    }
    if found.is_empty() {
        return Err(bad(
            "hands",
            format!(
                "no hand is ever detected: LEFT_HAND_LANDMARKS and RIGHT_HAND_LANDMARKS are all-zero in all {} frame(s)",
                pose.frames
            ),
        ));
    }
    let span = if opts.trim {
        let metres = scale.metres_per_unit;
        found
            .iter()
            .map(|(_, _, raw, depth)| still_span(raw, *depth, metres, fps))
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
            .expect("a hand")
    } else {
        (0, pose.frames - 1)
    };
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
    for (side, component, raw, depth) in found {
        let raw = &raw[range.clone()];
        if raw.iter().all(|f| f.is_none()) {
            continue; // this hand is only seen outside the other hand's still span
        }
        let hand = retarget_hand(model, side, raw, depth, &scale, opts, &rest)
            .map_err(|problem| bad(&component, problem))?;
        for (f, q) in frames.iter_mut().zip(&hand.frames) {
            for &d in &hand.dofs {
                f[d] = q[d];
            }
        }
        report.hands.push(hand.report);
    }
    // Smooth every joint's track, then make sure of the limits.
    for (d, dof) in model.dofs().iter().enumerate() {
        let track: Vec<f64> = frames.iter().map(|f| f[d]).collect();
        let smoothed = gaussian(&track, opts.smooth);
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

/// Point indices of a hand component, in [`HAND_POINTS`] order.
fn hand_points(pose: &PoseFile, component: &str) -> Option<Vec<usize>> {
    HAND_POINTS
        .iter()
        .map(|p| pose.point_index(component, p))
        .collect()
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
    let mut mids = Vec::with_capacity(pose.frames);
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
    let v = [p[0] as f64, p[1] as f64, p[2] as f64];
    (c > 0.0 && v.iter().all(|x| x.is_finite())).then_some(v)
}

/// The hand's 21 points per frame (file units, z unscaled), `None` where it is missing or
/// implausibly far from the shoulders.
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
                // More than 1.5 m from the shoulders: an estimation error, not a hand.
                let w = body_axes([pts[0][0], pts[0][1], 0.0]);
                if (w - mid).norm() * scale.metres_per_unit > 1.5 {
                    return None;
                }
            }
            Some(pts)
        })
        .collect()
}

/// signbot's hand measured at the points MediaPipe marks: the length of each of
/// [`ALL_BONES`], so that the depth fit knows what a hand's proportions are.
fn reference_bones(model: &Model, side: &str) -> Result<[f64; 20], String> {
    let link = |n: &str| {
        model
            .link(&format!("{side}_{n}"))
            .map_err(|e| e.to_string())
    };
    let mut points = vec![link("hand_link")?];
    for l in ["metacarpal_link", "proximal_link", "distal_link", "tip"] {
        points.push(link(&format!("thumb_{l}"))?);
    }
    for finger in ["index", "middle", "ring", "little"] {
        for l in ["proximal_link", "intermediate_link", "distal_link", "tip"] {
            points.push(link(&format!("{finger}_{l}"))?);
        }
    }
    let poses = model.link_poses(&model.zero_pose());
    let mut out = [0.0; 20];
    for (o, &(a, b)) in out.iter_mut().zip(&ALL_BONES) {
        *o = (poses[points[b]].translation.vector - poses[points[a]].translation.vector).norm();
    }
    Ok(out)
}

/// The depth factor for the hand's z. A bone pointing toward the camera looks short in the
/// image; with the right factor every frame's 3D bone lengths are one hand's, so the factor
/// is the one under which each frame's bones best fit signbot's hand proportions at that
/// frame's best size (least squares, relative to the size), summed over the frames.
fn depth_scale(raw: &[Option<Vec<[f64; 3]>>], reference: &[f64; 20]) -> f64 {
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
    links: [usize; 4],
}

fn finger_chains(model: &Model, side: &str) -> Result<Vec<FingerChain>, String> {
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
        out.push(FingerChain {
            dofs: [dof(spread)?, dof("prox")?, dof("inter")?, dof("dist")?],
            links: [
                link(links[0])?,
                link(links[1])?,
                link(links[2])?,
                link(links[3])?,
            ],
        });
    }
    Ok(out)
}

fn retarget_hand(
    model: &Model,
    side: &'static str,
    raw: &[Option<Vec<[f64; 3]>>],
    s: f64,
    scale: &Scale,
    opts: &Options,
    rest: &[f64],
) -> Result<HandResult, String> {
    let fingers = finger_chains(model, side)?;
    let hand_link = model
        .link(&format!("{side}_hand_link"))
        .map_err(|e| e.to_string())?;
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
    // Metres per unit: shoulders if the file has them, else the hand's size.
    let metres = if scale.metres_per_unit > 0.0 {
        scale.metres_per_unit
    } else {
        let palms: Vec<f64> = body
            .iter()
            .flatten()
            .map(|p| (p[9] - p[0]).norm())
            .collect();
        PALM_LENGTH * palms.len() as f64 / palms.iter().sum::<f64>().max(1e-9)
    };
    // Wrist positions relative to the shoulder midpoint (m, body axes), sideways and up only.
    let wrists: Vec<Option<Vector3<f64>>> = body
        .iter()
        .enumerate()
        .map(|(f, p)| {
            p.as_ref().map(|p| {
                let mid = scale.shoulder_mid[f].unwrap_or_else(Vector3::zeros);
                let rel = (p[0] - Vector3::new(p[0].x, mid.y, mid.z)) * metres;
                Vector3::new(0.0, rel.y, rel.z)
            })
        })
        .collect();
    let present: Vec<Vector3<f64>> = wrists.iter().flatten().copied().collect();
    let mean = present.iter().sum::<Vector3<f64>>() / present.len() as f64;
    let forward = Vector3::new(opts.depth, 0.0, 0.0);
    let target = |w: &Vector3<f64>| -> Vector3<f64> {
        match opts.placement {
            Placement::Recorded => our_mid + forward + w,
            Placement::Neutral => {
                // In front of the shoulder, a little inward and below it.
                let inward = if side == "right" { 1.0 } else { -1.0 } * NEUTRAL_INWARD;
                our_shoulder + forward + Vector3::new(0.0, inward, -NEUTRAL_DROP) + (w - mean)
            }
        }
    };

    let mut q = rest.to_vec();
    let mut last_cost = None;
    let mut solved: Vec<Option<Vec<f64>>> = vec![None; raw.len()];
    let (mut bone_err, mut bones) = (0.0, 0usize);
    let (mut wrist_err, mut rot_err) = (0.0f64, 0.0f64);
    for (f, pts) in body.iter().enumerate() {
        let Some(p) = pts else { continue };
        let rotation = hand_rotation(p).ok_or_else(|| {
            format!("frame {f}: the hand's knuckles are degenerate (coincident points)")
        })?;
        let inv = rotation.inverse();
        for (chain_k, finger) in fingers.iter().enumerate() {
            let wanted: Vec<Vector3<f64>> = FINGER_BONES[chain_k]
                .iter()
                .map(|&(a, b)| {
                    (inv * (p[b] - p[a]))
                        .try_normalize(1e-12)
                        .unwrap_or_default()
                })
                .collect();
            let err = if last_cost.is_none() {
                // The first frame has no previous solution to start from: try a straight, a
                // half-bent and a closed finger and keep the best fit.
                let mut best: Option<(f64, Vec<f64>)> = None;
                for bend in [0.0, 0.8, 1.5] {
                    let mut trial = q.clone();
                    for &d in &finger.dofs[1..] {
                        trial[d] = model.dofs()[d].clamp(bend);
                    }
                    let e = fit_finger(model, hand_link, finger, &wanted, &mut trial);
                    if best.as_ref().is_none_or(|(b, _)| e < *b) {
                        best = Some((e, trial));
                    }
                }
                let (e, trial) = best.expect("three starts");
                q = trial;
                e
            } else {
                fit_finger(model, hand_link, finger, &wanted, &mut q)
            };
            bone_err += err;
            bones += 3;
        }
        let goal = IkGoal {
            site: hand_link,
            position: target(wrists[f].as_ref().expect("present")),
            orientation: Some((hand_link, rotation)),
        };
        let r = solve_arm(model, &mut q, &chain, &goal, &mut last_cost);
        wrist_err = wrist_err.max(r.position_error);
        rot_err = rot_err.max(r.orientation_error);
        solved[f] = Some(q.clone());
    }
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
            bone_error_deg: (bone_err / bones.max(1) as f64).to_degrees(),
            wrist_error_m: wrist_err,
            orientation_error_deg: rot_err.to_degrees(),
        },
    })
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

/// The hand frame of signbot's `hand_link` from the wrist and knuckles (body axes).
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
fn finger_directions(
    model: &Model,
    hand_link: usize,
    chain: &FingerChain,
    q: &[f64],
) -> [Vector3<f64>; 3] {
    let poses = model.link_poses(q);
    let inv = poses[hand_link].inverse();
    let p: Vec<Vector3<f64>> = chain
        .links
        .iter()
        .map(|&l| {
            inv.transform_point(&poses[l].translation.vector.into())
                .coords
        })
        .collect();
    [
        (p[1] - p[0]).normalize(),
        (p[2] - p[1]).normalize(),
        (p[3] - p[2]).normalize(),
    ]
}

/// Damped Gauss-Newton on one finger's four joints, inside their limits, so that its bone
/// directions match `wanted`; returns the mean remaining angle (rad) per bone summed over the
/// three bones.
fn fit_finger(
    model: &Model,
    hand_link: usize,
    chain: &FingerChain,
    wanted: &[Vector3<f64>],
    q: &mut [f64],
) -> f64 {
    let residual = |q: &[f64]| -> ([f64; 9], f64) {
        let dirs = finger_directions(model, hand_link, chain, q);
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
    let dirs = finger_directions(model, hand_link, chain, q);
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
