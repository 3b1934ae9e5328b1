//! Signs written from their phonology, compiled into reference clips.
//!
//! A sign file (TOML, one per sign) lists timed keyframes. In each key a hand can take a
//! handshape, put one of its points (thumb tip, a fingertip, the palm, the wrist) at a named
//! body location plus an offset, and face its palm and fingers in given directions; it can
//! also set joints explicitly, or wiggle its fingers. A hand not mentioned in a key keeps its
//! previous target, and fields not given in a hand's entry keep their previous values.
//!
//! ```toml
//! gloss = "FATHER"
//! wlasl = "69318"
//! description = "open 5-hand, thumb taps the forehead twice"
//!
//! [[key]]
//! name = "near"
//! after = 0.6            # seconds since the previous key (the first: since the rest pose)
//! right = { handshape = "5", site = "thumb_tip", location = "forehead",
//!           offset = [0.04, 0.0, 0.0], palm = "left", fingers = "up" }
//!
//! [[key]]
//! name = "touch"
//! after = 0.25
//! hold = 0.15            # stay this long
//! right = { offset = [0.0, 0.0, 0.0] }
//!
//! [[repeat]]             # play keys near..touch twice in all
//! from = "near"
//! to = "touch"
//! times = 2
//! ```
//!
//! Compiling starts and ends in the rest pose, moves between key poses with minimum-jerk
//! timing (`10τ³ − 15τ⁴ + 6τ⁵`), solves each key's arm pose by [`crate::model::ik`] from the
//! previous one, and samples the result into a looping [`Clip`]. Offsets are metres in body
//! axes (x forward, y to the signer's left, z up); directions are `up`, `down`, `left`,
//! `right`, `forward`, `back` (the signer's) or a vector. A key with `pass = true` is moved
//! through without stopping: a run of them is one minimum-jerk move from the key before to
//! the key after, along a Catmull-Rom curve through their poses. `limit_margin_deg` (top
//! level) keeps every key's arm joints that far inside their limits where the key can be
//! reached so.

use super::handform;
use super::handshape::{self, Handshape};
use super::{Clip, LoopMode, MotionError};
use crate::model::ik::{self, IkGoal, IkOptions};
use crate::model::places;
use crate::model::{Hand, Model};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::f64::consts::TAU;
use std::path::Path;

/// Errors reading or compiling a sign.
#[derive(Debug, thiserror::Error)]
pub enum SignError {
    /// The file could not be read, or its TOML is malformed or has an unknown or mistyped
    /// field (with line and column).
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// A value is wrong; `place` names the key and field.
    #[error("{path}: {place}: {problem}")]
    Invalid {
        /// The file.
        path: String,
        /// Key and field, e.g. `key 2 ("touch"), right.handshape`.
        place: String,
        /// What is wrong.
        problem: String,
    },
    /// The sign's clip failed its own checks.
    #[error(transparent)]
    Motion(#[from] MotionError),
}

/// A direction in body axes.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Direction {
    /// `up`, `down`, `left`, `right`, `forward`, `back`.
    Named(String),
    /// A vector (need not be unit).
    Vector([f64; 3]),
}

impl Direction {
    fn vector(&self) -> Result<Vector3<f64>, String> {
        let v = match self {
            Direction::Named(n) => match n.as_str() {
                "up" => Vector3::z(),
                "down" => -Vector3::z(),
                "left" => Vector3::y(),
                "right" => -Vector3::y(),
                "forward" => Vector3::x(),
                "back" => -Vector3::x(),
                other => {
                    return Err(format!(
                        "unknown direction `{other}`; use up, down, left, right, forward, back or [x, y, z]"
                    ))
                }
            },
            Direction::Vector(v) => Vector3::from(*v),
        };
        if !(v.iter().all(|x| x.is_finite()) && v.norm() > 1e-6) {
            return Err(format!("{v:?} is not a direction"));
        }
        Ok(v.normalize())
    }
}

/// Finger wiggle: the four fingers flex and extend out of phase, as in SNOW.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Wiggle {
    /// Peak flexion change (rad).
    pub amplitude: f64,
    /// Cycles per second.
    pub hz: f64,
}

/// What one hand does in a key. Absent fields keep the hand's previous value.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HandKey {
    /// Handshape name.
    pub handshape: Option<String>,
    /// The hand point placed at the location: `palm`, `wrist`, `thumb_tip`, `index_tip`, ...
    pub site: Option<String>,
    /// Body location: `forehead`, `nose`, `mouth`, `chin`, `chest`, `neutral`, `shoulder`, or
    /// `rest` (arm down, hand relaxed).
    pub location: Option<String>,
    /// Offset from the location (m, body axes).
    pub offset: Option<[f64; 3]>,
    /// Direction the palm faces.
    pub palm: Option<Direction>,
    /// Direction the fingers point.
    pub fingers: Option<Direction>,
    /// Joint values set after the pose is solved (names without the side prefix are taken
    /// on this hand's side, e.g. `wrist_flexion_joint`).
    #[serde(default)]
    pub joints: BTreeMap<String, f64>,
    /// Finger wiggle during this key's movement and hold.
    pub wiggle: Option<Wiggle>,
}

/// One keyframe.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Key {
    /// Name, for repeats and error messages.
    pub name: Option<String>,
    /// Seconds from the previous key (the first key: from the rest pose).
    pub after: f64,
    /// Seconds to stay in this pose.
    #[serde(default)]
    pub hold: f64,
    /// The hands move through this key without stopping (a via point, as round a
    /// circle); it takes no hold. A run of passing keys is one move from the key before
    /// the run to the key after it.
    #[serde(default)]
    pub pass: bool,
    /// Dominant (right) hand.
    pub right: Option<HandKey>,
    /// Left hand.
    pub left: Option<HandKey>,
}

/// A span of keys played `times` times in all.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Repeat {
    /// First key's name.
    pub from: String,
    /// Last key's name.
    pub to: String,
    /// Total number of times the span is played (≥ 1).
    pub times: usize,
}

/// A sign file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sign {
    /// English gloss, e.g. `FATHER`.
    pub gloss: String,
    /// WLASL video id of a reference performance, if any.
    pub wlasl: Option<String>,
    /// How the sign is made, in words.
    #[serde(default)]
    pub description: String,
    /// Samples per second of the compiled clip.
    #[serde(default = "default_fps")]
    pub fps: f64,
    /// Seconds from the last key back to rest.
    #[serde(default = "default_return")]
    pub return_after: f64,
    /// Keyframes, in order.
    #[serde(rename = "key")]
    pub keys: Vec<Key>,
    /// Repeated spans.
    #[serde(rename = "repeat", default)]
    pub repeats: Vec<Repeat>,
    /// Degrees every arm joint's key poses keep inside its limits (0: up to the limit), so
    /// that a servo's overshoot does not drive the joint into its stop; a key out of reach
    /// so is posed up to the limits.
    #[serde(default)]
    pub limit_margin_deg: f64,
    /// For a sign compiled from ASL-LEX ([`super::asllex`]): the entry and its codes.
    pub asl_lex: Option<AslLexSource>,
}

/// The ASL-LEX 2.0 entry a sign file was compiled from: what names it, what it codes, and
/// what the compiler chose where ASL-LEX codes nothing.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AslLexSource {
    /// `EntryID`, e.g. `thank_you`, `eat_1`, `this/it`.
    pub entry: String,
    /// `LemmaID`.
    pub lemma: String,
    /// The words it is named by: its entry ID's and its dominant English translation.
    pub words: Vec<String>,
    /// Its other English translations.
    pub translations: Vec<String>,
    /// Mean frequency rating by deaf signers, 1–7.
    pub frequency: f64,
    /// `SignDuration(ms)`, if coded.
    pub duration_ms: Option<f64>,
    /// Per morpheme (one, or several for a compound): the codes, column name without its
    /// morpheme suffix and version (`Handshape`, `MinorLocation`, ...) to value as written.
    pub morpheme: Vec<BTreeMap<String, String>>,
    /// The parameters the compiler chose by rule, not coded (palm orientation, movement
    /// direction and size, ...), each with the rule's outcome.
    pub chosen: Vec<String>,
}

fn default_fps() -> f64 {
    60.0
}

fn default_return() -> f64 {
    0.6
}

/// How well each key was reached.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CompileReport {
    /// Per key (after repeats are expanded) and hand, in playing order.
    pub hands: Vec<HandCheck>,
    /// Every key in playing order: (key label, time the pose is reached, time it is left).
    pub keys: Vec<(String, f64, f64)>,
    /// Clip length (s).
    pub duration: f64,
}

/// How one hand reached one key on the body compiled for.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct HandCheck {
    /// The key's label.
    pub key: String,
    /// `right` or `left`.
    pub side: String,
    /// The hand point placed (`thumb_tip`, `palm`, ...) and the location it goes to.
    pub site: String,
    /// Body location (`rest` for a hand at rest).
    pub location: String,
    /// Distance (m) between the placed point and its target.
    pub location_error: f64,
    /// Angle (deg) between the palm's direction and the one asked for, where one is.
    pub palm_error_deg: Option<f64>,
    /// Angle (deg) between the fingers' direction and the one asked for, where one is.
    pub fingers_error_deg: Option<f64>,
    /// The handshape held, if one is named.
    pub handshape: Option<String>,
    /// Largest fingertip distance (m) from the handshape scaled to this hand.
    pub fingertip_error: f64,
    /// Fingers the handshape extends that this hand does not have: it cannot form it.
    pub cannot_form: Vec<String>,
    /// Arm joints at a limit.
    pub at_limit: Vec<String>,
}

/// Largest distance (m) between a key's target and where the hand gets before compiling
/// refuses the sign.
pub const MAX_POSITION_ERROR: f64 = 0.01;

/// The relaxed standing pose signs start and end in.
pub fn rest_pose(model: &Model) -> Vec<f64> {
    let mut q = model.zero_pose();
    for side in ["right", "left"] {
        for (joint, v) in [
            ("shoulder_flexion_joint", 0.08),
            ("shoulder_abduction_joint", 0.06),
            ("elbow_joint", 0.3),
            ("wrist_flexion_joint", 0.1),
        ] {
            if let Ok(d) = model.dof(&format!("{side}_{joint}")) {
                q[d] = model.dofs()[d].clamp(v);
            }
        }
        relaxed_hand().apply(model, side, &mut q);
    }
    q
}

/// A relaxed, slightly curled hand.
fn relaxed_hand() -> Handshape {
    *handshape::find("lax").expect("the library has the relaxed hand")
}

/// A hand's accumulated target.
#[derive(Clone, Debug, Default)]
struct HandState {
    handshape: Option<String>,
    site: String,
    location: String,
    offset: [f64; 3],
    palm: Option<Direction>,
    fingers: Option<Direction>,
    joints: BTreeMap<String, f64>,
}

impl Sign {
    /// Reads a sign file.
    pub fn load(path: &Path) -> Result<Self, SignError> {
        let text = crate::file::read_text(path)?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses sign TOML; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, SignError> {
        let sign: Sign = crate::file::parse_toml(text, origin)?;
        let bad = |place: &str, problem: String| SignError::Invalid {
            path: origin.into(),
            place: place.into(),
            problem,
        };
        if sign.keys.is_empty() {
            return Err(bad("key", "a sign needs at least one [[key]]".into()));
        }
        if !(sign.fps.is_finite() && sign.fps >= 10.0 && sign.fps <= 1000.0) {
            return Err(bad(
                "fps",
                format!("{} is not between 10 and 1000", sign.fps),
            ));
        }
        if !(sign.return_after.is_finite() && sign.return_after > 0.0) {
            return Err(bad(
                "return_after",
                format!("{} must be positive", sign.return_after),
            ));
        }
        for (i, k) in sign.keys.iter().enumerate() {
            let label = key_label(i, k);
            if !(k.after.is_finite() && k.after > 0.0 && k.after <= 60.0) {
                return Err(bad(
                    &format!("{label}, after"),
                    format!("{} must be in (0, 60] s", k.after),
                ));
            }
            if !(k.hold.is_finite() && k.hold >= 0.0 && k.hold <= 60.0) {
                return Err(bad(
                    &format!("{label}, hold"),
                    format!("{} must be in [0, 60] s", k.hold),
                ));
            }
            if k.pass && k.hold > 0.0 {
                return Err(bad(
                    &format!("{label}, hold"),
                    format!("{} s: a passing key (pass = true) is not held", k.hold),
                ));
            }
        }
        if !(sign.limit_margin_deg.is_finite() && (0.0..=10.0).contains(&sign.limit_margin_deg)) {
            return Err(bad(
                "limit_margin_deg",
                format!("{} is not between 0 and 10", sign.limit_margin_deg),
            ));
        }
        for r in &sign.repeats {
            let find = |n: &str| sign.keys.iter().position(|k| k.name.as_deref() == Some(n));
            let (Some(a), Some(b)) = (find(&r.from), find(&r.to)) else {
                return Err(bad(
                    "repeat",
                    format!("`{}`..`{}`: both must name keys", r.from, r.to),
                ));
            };
            if a > b || r.times == 0 || r.times > 20 {
                return Err(bad(
                    "repeat",
                    format!(
                        "`{}`..`{}` × {}: from must come first, times 1..=20",
                        r.from, r.to, r.times
                    ),
                ));
            }
        }
        Ok(sign)
    }

    /// Keys in playing order, repeats expanded: (index into `keys`, label).
    fn timeline(&self, origin: &str) -> Result<Vec<(usize, String)>, SignError> {
        let index = |n: &str| {
            self.keys
                .iter()
                .position(|k| k.name.as_deref() == Some(n))
                .expect("checked on load")
        };
        let mut spans: Vec<(usize, usize, usize)> = self
            .repeats
            .iter()
            .map(|r| (index(&r.from), index(&r.to), r.times))
            .collect();
        spans.sort();
        for w in spans.windows(2) {
            if w[1].0 <= w[0].1 {
                return Err(SignError::Invalid {
                    path: origin.into(),
                    place: "repeat".into(),
                    problem: "repeated spans overlap".into(),
                });
            }
        }
        let mut out = Vec::new();
        let mut i = 0;
        while i < self.keys.len() {
            match spans.iter().find(|s| s.0 == i) {
                Some(&(a, b, times)) => {
                    for rep in 0..times {
                        for k in a..=b {
                            out.push((
                                k,
                                format!("{} (pass {})", key_label(k, &self.keys[k]), rep + 1),
                            ));
                        }
                    }
                    i = b + 1;
                }
                None => {
                    out.push((i, key_label(i, &self.keys[i])));
                    i += 1;
                }
            }
        }
        Ok(out)
    }

    /// Compiles the sign into a looping clip for `model`.
    pub fn compile(&self, model: &Model, origin: &str) -> Result<(Clip, CompileReport), SignError> {
        let timeline = self.timeline(origin)?;
        let rest = rest_pose(model);
        let (waypoints, report) = self.waypoints(model, &timeline, rest, origin)?;
        let frames = self.sample(model, &waypoints, report.duration);
        let clip = Clip::new(
            &self.gloss.to_lowercase(),
            self.fps,
            LoopMode::Wrap,
            model.dof_names(),
            frames,
            &format!("sign file {origin}"),
        )?;
        Ok((clip, report))
    }

    /// Poses every key of `timeline` in turn, timed from rest and back to rest.
    fn waypoints(
        &self,
        model: &Model,
        timeline: &[(usize, String)],
        rest: Vec<f64>,
        origin: &str,
    ) -> Result<(Vec<Waypoint>, CompileReport), SignError> {
        let mut hands = [HandState::default(), HandState::default()];
        for h in &mut hands {
            h.site = "palm".into();
            h.location = "rest".into();
        }
        let mut waypoints = vec![Waypoint {
            arrive: 0.0,
            leave: 0.0,
            pose: rest.clone(),
            wiggle: [None, None],
            pass: false,
        }];
        let mut report = CompileReport::default();
        let mut t = 0.0;
        for (k, label) in timeline {
            let key = &self.keys[*k];
            let mut pose = waypoints.last().expect("rest first").pose.clone();
            let mut wiggle = [None, None];
            let mut checks = Vec::with_capacity(2);
            for s in solve_order(key, &hands) {
                let side = ["right", "left"][s];
                let entry = if s == 0 { &key.right } else { &key.left };
                let fail = |(field, problem): (&str, String)| {
                    self.invalid(origin, &format!("{label}, {side}.{field}"), problem)
                };
                if let Some(e) = entry {
                    merge(&mut hands[s], e);
                    wiggle[s] = e.wiggle;
                    check_wiggle(e.wiggle).map_err(fail)?;
                }
                let margin = self.limit_margin_deg.to_radians();
                let mut check =
                    reach(model, side, &hands[s], &rest, margin, &mut pose).map_err(fail)?;
                check.key = label.clone();
                checks.push((s, check));
            }
            checks.sort_by_key(|c| c.0);
            report.hands.extend(checks.into_iter().map(|c| c.1));
            t += key.after;
            let arrive = t;
            t += key.hold;
            report.keys.push((label.clone(), arrive, t));
            waypoints.push(Waypoint {
                arrive,
                leave: t,
                pose,
                wiggle,
                pass: key.pass,
            });
        }
        t += self.return_after;
        waypoints.push(Waypoint {
            arrive: t,
            leave: t,
            pose: rest,
            wiggle: [None, None],
            pass: false,
        });
        report.duration = t;
        Ok((waypoints, report))
    }

    /// The clip's frames: `waypoints` sampled at the sign's rate over `duration`.
    fn sample(&self, model: &Model, waypoints: &[Waypoint], duration: f64) -> Vec<Vec<f64>> {
        let wiggle_dofs = wiggle_dofs(model);
        let n_frames = (duration * self.fps).round().max(2.0) as usize;
        let mut frames = Vec::with_capacity(n_frames);
        for i in 0..n_frames {
            let time = i as f64 / self.fps;
            frames.push(frame_at(model, waypoints, &wiggle_dofs, time));
        }
        frames
    }

    fn invalid(&self, origin: &str, place: &str, problem: String) -> SignError {
        SignError::Invalid {
            path: origin.into(),
            place: place.into(),
            problem,
        }
    }
}

/// Which hand is posed first in `key` (0 right, 1 left): the one the other is placed on
/// (`other_palm`, ...) goes first, since the other's target moves with it.
fn solve_order(key: &Key, hands: &[HandState; 2]) -> [usize; 2] {
    let location = |s: usize, entry: &Option<HandKey>| {
        entry
            .as_ref()
            .and_then(|e| e.location.clone())
            .unwrap_or_else(|| hands[s].location.clone())
    };
    if location(0, &key.right).starts_with("other_") {
        [1, 0]
    } else {
        [0, 1]
    }
}

fn key_label(i: usize, k: &Key) -> String {
    match &k.name {
        Some(n) => format!("key {} (\"{n}\")", i + 1),
        None => format!("key {}", i + 1),
    }
}

fn merge(state: &mut HandState, e: &HandKey) {
    if let Some(h) = &e.handshape {
        state.handshape = Some(h.clone());
    }
    if let Some(s) = &e.site {
        state.site = s.clone();
    }
    if let Some(l) = &e.location {
        state.location = l.clone();
    }
    if let Some(o) = e.offset {
        state.offset = o;
    }
    if e.palm.is_some() {
        state.palm = e.palm.clone();
    }
    if e.fingers.is_some() {
        state.fingers = e.fingers.clone();
    }
    if !e.joints.is_empty() {
        state.joints = e.joints.clone();
    }
}

/// `10τ³ − 15τ⁴ + 6τ⁵`: position of a minimum-jerk move at fraction τ of its time.
pub fn minimum_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// A key pose with its times: reached at `arrive`, left at `leave`.
struct Waypoint {
    arrive: f64,
    leave: f64,
    pose: Vec<f64>,
    /// Per hand (right, left): the wiggle during the move to this pose and its hold.
    wiggle: [Option<Wiggle>; 2],
    /// Passed through without stopping (a via point).
    pass: bool,
}

/// Refuses a wiggle outside ±1 rad or (0, 20] Hz; errors are (field, problem).
fn check_wiggle(wiggle: Option<Wiggle>) -> Result<(), (&'static str, String)> {
    if let Some(w) = wiggle {
        if !(w.amplitude.is_finite()
            && w.amplitude.abs() <= 1.0
            && w.hz.is_finite()
            && w.hz > 0.0
            && w.hz <= 20.0)
        {
            return Err((
                "wiggle",
                "amplitude must be within ±1 rad and hz in (0, 20]".into(),
            ));
        }
    }
    Ok(())
}

/// Poses one hand for a key (see [`pose_hand`]), refusing a target it stays too far from.
fn reach(
    model: &Model,
    side: &str,
    hand: &HandState,
    rest: &[f64],
    margin: f64,
    pose: &mut [f64],
) -> Result<HandCheck, (&'static str, String)> {
    let start = pose.to_vec();
    let mut check = pose_hand(model, side, hand, rest, margin, pose)?;
    if check.location_error > MAX_POSITION_ERROR && margin > 0.0 {
        // Out of reach inside the margin: the limits themselves, rather than no sign (the
        // check then lists the joints at a limit).
        pose.copy_from_slice(&start);
        check = pose_hand(model, side, hand, rest, 0.0, pose)?;
    }
    if check.location_error > MAX_POSITION_ERROR {
        return Err((
            "location",
            format!(
                "the {} cannot reach {} + offset: it stays {:.1} cm away",
                hand.site,
                hand.location,
                check.location_error * 100.0
            ),
        ));
    }
    Ok(check)
}

/// Per hand (right, left): the finger DoFs a wiggle moves, with their phases and the sign
/// of flexion (the way the joint's larger range goes).
fn wiggle_dofs(model: &Model) -> [Vec<(usize, f64, f64)>; 2] {
    ["right", "left"].map(|side| {
        let mut v = Vec::new();
        let Some(hand) = model.hand(side) else {
            return v;
        };
        for (i, f) in ["index", "middle", "ring", "little"].iter().enumerate() {
            // The two flexions nearest the knuckle.
            let flexions = hand
                .finger(f)
                .unwrap_or_default()
                .iter()
                .filter(|&&d| model.dofs()[d].class == crate::model::JointClass::Finger);
            for &d in flexions.take(2) {
                let dof = &model.dofs()[d];
                let flex = if dof.upper.abs() >= dof.lower.abs() {
                    1.0
                } else {
                    -1.0
                };
                v.push((d, i as f64 * TAU / 4.0, flex));
            }
        }
        v
    })
}

/// The pose at `time`: a minimum-jerk move between waypoints, plus any wiggle.
fn frame_at(
    model: &Model,
    waypoints: &[Waypoint],
    wiggle_dofs: &[Vec<(usize, f64, f64)>; 2],
    time: f64,
) -> Vec<f64> {
    // The waypoint whose move or hold contains `time`.
    let w = waypoints
        .iter()
        .position(|w| time <= w.leave)
        .unwrap_or(waypoints.len() - 1)
        .max(1);
    let (prev, next) = (&waypoints[w - 1], &waypoints[w]);
    let mut q = if time < next.arrive && (prev.pass || next.pass) {
        let mut q = glide(waypoints, w, time);
        // The curve may swing past a pose it passes; never past a limit.
        for (d, v) in q.iter_mut().enumerate() {
            *v = model.dofs()[d].clamp(*v);
        }
        q
    } else {
        // Held at `next` from its arrival (a + (b − a)·1, as every shipped clip was made).
        let s = if time >= next.arrive {
            1.0
        } else {
            minimum_jerk((time - prev.leave) / (next.arrive - prev.leave))
        };
        prev.pose
            .iter()
            .zip(&next.pose)
            .map(|(a, b)| a + (b - a) * s)
            .collect()
    };
    for (dofs, wiggle) in wiggle_dofs.iter().zip(&next.wiggle) {
        if let Some(wg) = wiggle {
            // Fade in and out over the key's span so the clip stays smooth.
            let span = (next.leave - prev.leave).max(1e-9);
            let u = ((time - prev.leave) / span).clamp(0.0, 1.0);
            let envelope = (std::f64::consts::PI * u).sin().powi(2);
            for &(d, phase, flex) in dofs {
                let osc = flex
                    * wg.amplitude
                    * envelope
                    * (TAU * wg.hz * (time - prev.leave) + phase).sin();
                q[d] = model.dofs()[d].clamp(q[d] + osc);
            }
        }
    }
    q
}

/// The pose at `time` on the move into waypoint `w`, which passes through waypoints: one
/// move from the last stop before them to the first stop after, a Catmull-Rom curve through
/// the passing poses in joint space whose parameter eases in and out (minimum jerk) over the
/// whole run, so the hands slow down only at its ends.
fn glide(waypoints: &[Waypoint], w: usize, time: f64) -> Vec<f64> {
    let mut a = w - 1;
    while a > 0 && waypoints[a].pass {
        a -= 1;
    }
    let mut b = w;
    while b + 1 < waypoints.len() && waypoints[b].pass {
        b += 1;
    }
    let (t0, t1) = (waypoints[a].leave, waypoints[b].arrive);
    let u = minimum_jerk((time - t0) / (t1 - t0).max(1e-9)) * (b - a) as f64;
    let i = (u.floor() as usize).min(b - a - 1);
    let s = u - i as f64;
    let (k0, k1) = (a + i, a + i + 1);
    let pose = |k: usize| &waypoints[k].pose;
    // Tangents per unit of the parameter: central at a passing pose, one-sided at a stop.
    let tangent = |k: usize, d: usize| {
        let (lo, hi) = (if k > a { k - 1 } else { k }, if k < b { k + 1 } else { k });
        (pose(hi)[d] - pose(lo)[d]) / (hi - lo) as f64
    };
    let (h00, h10) = (
        2.0 * s * s * s - 3.0 * s * s + 1.0,
        s * s * s - 2.0 * s * s + s,
    );
    let (h01, h11) = (-2.0 * s * s * s + 3.0 * s * s, s * s * s - s * s);
    (0..pose(k0).len())
        .map(|d| {
            h00 * pose(k0)[d] + h10 * tangent(k0, d) + h01 * pose(k1)[d] + h11 * tangent(k1, d)
        })
        .collect()
}

/// Poses one arm and hand into `pose`, its arm joints `margin` (rad) inside their limits;
/// returns how well it got there, or the failing field and why.
fn pose_hand(
    model: &Model,
    side: &str,
    hand: &HandState,
    rest: &[f64],
    margin: f64,
    pose: &mut [f64],
) -> Result<HandCheck, (&'static str, String)> {
    let chain = ik::arm_chain(model, side);
    let shape = find_handshape(hand)?;
    let formed = handform::form(shape.unwrap_or(&relaxed_hand()), model, side);
    for &(d, v) in &formed.joints {
        pose[d] = v;
    }
    let mut check = HandCheck {
        side: side.to_owned(),
        site: hand.site.clone(),
        location: hand.location.clone(),
        handshape: shape.map(|h| h.name.to_owned()),
        fingertip_error: formed.tip_error,
        cannot_form: if shape.is_some() {
            formed.missing.iter().map(|f| f.to_string()).collect()
        } else {
            Vec::new()
        },
        ..HandCheck::default()
    };
    if hand.location == "rest" {
        for &d in &chain {
            pose[d] = rest[d];
        }
    } else {
        let goal = ik_goal(model, side, hand, pose)?;
        check.location_error = solve_position_first(model, pose, &chain, &goal, margin);
        if let (Some(p), Some(f)) = (&hand.palm, &hand.fingers) {
            let (palm, fingers) = hand_directions(model, side, pose);
            let angle = |a: Vector3<f64>, b: Vector3<f64>| a.angle(&b).to_degrees();
            check.palm_error_deg = p.vector().ok().map(|want| angle(palm, want));
            check.fingers_error_deg = f.vector().ok().map(|want| angle(fingers, want));
        }
    }
    set_joints(model, side, hand, pose)?;
    check.at_limit = at_limit(model, &chain, pose);
    Ok(check)
}

/// The joints of `chain` within 1 mrad of a limit in `pose`, by name.
pub fn at_limit(model: &Model, chain: &[usize], pose: &[f64]) -> Vec<String> {
    chain
        .iter()
        .filter(|&&d| {
            let dof = &model.dofs()[d];
            pose[d] <= dof.lower + 1e-3 || pose[d] >= dof.upper - 1e-3
        })
        .map(|&d| model.dofs()[d].name.clone())
        .collect()
}

/// The world directions the palm faces and the fingers point, of `side`'s hand in `pose`.
pub fn hand_directions(model: &Model, side: &str, pose: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    let Some((hand, wrist)) = model
        .hand(side)
        .and_then(|h| Some((h, h.sites.get("wrist")?)))
    else {
        return (Vector3::zeros(), Vector3::zeros());
    };
    let r = model.link_poses(pose)[wrist.link].rotation * hand.frame;
    let y = r * Vector3::y();
    let palm = if side == "right" { y } else { -y };
    (palm, -(r * Vector3::z()))
}

/// The hand's named handshape, if it has one.
fn find_handshape(hand: &HandState) -> Result<Option<&'static Handshape>, (&'static str, String)> {
    match &hand.handshape {
        Some(name) => Ok(Some(handshape::find(name).ok_or_else(|| {
            (
                "handshape",
                format!(
                    "unknown handshape `{name}`; known: {}",
                    handshape::names().join(", ")
                ),
            )
        })?)),
        None => Ok(None),
    }
}

/// Where the hand's site must go and how the hand must turn, from the current `pose`.
fn ik_goal(
    model: &Model,
    side: &str,
    hand: &HandState,
    pose: &[f64],
) -> Result<IkGoal, (&'static str, String)> {
    // Body places and hand points come from the body description; points on the other
    // arm from its pose (model::places).
    let poses = model.link_poses(pose);
    let anchor = places::place(model, &hand.location, side, &poses).map_err(|e| ("location", e))?;
    let hand_sites = model
        .hand(side)
        .ok_or_else(|| ("location", format!("this body has no {side} hand")))?;
    let site = hand_sites.sites.get(&hand.site).ok_or_else(|| {
        (
            "site",
            format!(
                "unknown site `{}`; use {}",
                hand.site,
                hand_sites
                    .sites
                    .keys()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })?;
    let position = anchor + Vector3::from(hand.offset);
    if !position.iter().all(|v| v.is_finite()) {
        return Err(("offset", "must be finite".into()));
    }
    Ok(IkGoal {
        site: site.link,
        offset: site.offset,
        position,
        orientation: goal_orientation(side, hand, hand_sites)?,
    })
}

/// A link and the world rotation it must take.
type LinkRotation = (usize, UnitQuaternion<f64>);

/// The wrist link and its world rotation where both palm and fingers are given.
fn goal_orientation(
    side: &str,
    hand: &HandState,
    hand_sites: &Hand,
) -> Result<Option<LinkRotation>, (&'static str, String)> {
    match (&hand.palm, &hand.fingers) {
        (Some(p), Some(f)) => {
            let p = p.vector().map_err(|e| ("palm", e))?;
            let f = f.vector().map_err(|e| ("fingers", e))?;
            let wrist = hand_sites
                .sites
                .get("wrist")
                .ok_or_else(|| ("palm", format!("the {side} hand has no `wrist` site")))?;
            // The hand frame's rotation, carried to the wrist link's own axes.
            let frame = hand_rotation(side, &p, &f).map_err(|e| ("palm", e))?;
            Ok(Some((wrist.link, frame * hand_sites.frame.inverse())))
        }
        (None, None) => Ok(None),
        (Some(_), None) => Err(("fingers", "give fingers along with palm".into())),
        (None, Some(_)) => Err(("palm", "give palm along with fingers".into())),
    }
}

/// Solves the arm for `goal`, position first; returns the position error (m).
fn solve_position_first(
    model: &Model,
    pose: &mut [f64],
    chain: &[usize],
    goal: &IkGoal,
    margin: f64,
) -> f64 {
    let pos_err = solve_weighted(model, pose, chain, goal, margin);
    if pos_err <= MAX_POSITION_ERROR {
        return pos_err;
    }
    // Out of reach with the orientation asked for, from where the arm was: try the point
    // alone, from there and from the arm hanging down, and keep the closest. (Only where
    // compiling would otherwise fail, so signs that compile are unchanged by it.)
    let mut best = (pos_err, pose.to_vec());
    let free = IkGoal {
        orientation: None,
        ..goal.clone()
    };
    let mut hanging = pose.to_vec();
    for &d in chain {
        hanging[d] = model.dofs()[d].clamp_inside(0.0, margin);
    }
    for (start, g) in [
        (pose.to_vec(), &free),
        (hanging.clone(), goal),
        (hanging, &free),
    ] {
        let mut q = start;
        let e = solve_weighted(model, &mut q, chain, g, margin);
        if e < best.0 - 1e-4 {
            best = (e, q);
        }
    }
    pose.copy_from_slice(&best.1);
    best.0
}

/// Solves with less and less weight on orientation until the point lands.
fn solve_weighted(
    model: &Model,
    pose: &mut [f64],
    chain: &[usize],
    goal: &IkGoal,
    margin: f64,
) -> f64 {
    let mut pos_err = 0.0;
    for weight in [0.1, 0.03, 0.01, 0.003] {
        let opts = IkOptions {
            orientation_weight: weight,
            limit_margin: margin,
            ..IkOptions::default()
        };
        let r = ik::solve(model, pose, chain, goal, &opts);
        pos_err = r.position_error;
        if pos_err < 0.002 {
            break;
        }
    }
    pos_err
}

/// Sets the key's explicit joint values (names without a side prefix are on `side`).
fn set_joints(
    model: &Model,
    side: &str,
    hand: &HandState,
    pose: &mut [f64],
) -> Result<(), (&'static str, String)> {
    for (name, v) in &hand.joints {
        let full =
            if name.starts_with("right_") || name.starts_with("left_") || model.dof(name).is_ok() {
                name.clone()
            } else {
                format!("{side}_{name}")
            };
        let d = model
            .dof(&full)
            .map_err(|_| ("joints", format!("no joint `{full}`")))?;
        if !v.is_finite() {
            return Err(("joints", format!("`{full}` = {v} is not a number")));
        }
        pose[d] = model.dofs()[d].clamp(*v);
    }
    Ok(())
}

/// World rotation of a hand frame (see [`Hand::frame`]) whose palm faces `palm` and fingers
/// point along `fingers`: in it the fingers point −Z, the thumb +X, and the palm faces +Y on
/// the right hand, −Y on the left.
fn hand_rotation(
    side: &str,
    palm: &Vector3<f64>,
    fingers: &Vector3<f64>,
) -> Result<UnitQuaternion<f64>, String> {
    let f = fingers.normalize();
    let n = palm - f * palm.dot(&f);
    if n.norm() < 0.1 {
        return Err("palm and fingers point (nearly) the same way".into());
    }
    let n = n.normalize();
    let y = if side == "right" { n } else { -n };
    let z = -f;
    let x = y.cross(&z);
    let m = Matrix3::from_columns(&[x, y, z]);
    Ok(UnitQuaternion::from_rotation_matrix(
        &Rotation3::from_matrix_unchecked(m),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    const WAVE_TO_CHIN: &str = r#"
gloss = "TEST"
[[key]]
name = "up"
after = 0.5
right = { handshape = "5", site = "thumb_tip", location = "chin", offset = [0.03, 0.0, 0.0], palm = "left", fingers = "up" }
[[key]]
name = "touch"
after = 0.3
hold = 0.2
right = { offset = [0.0, 0.0, 0.0] }
[[repeat]]
from = "up"
to = "touch"
times = 2
"#;

    #[test]
    fn compiles_rest_to_rest_with_repeats() {
        let m = std::sync::Arc::new(Model::signbot());
        let sign = Sign::from_toml(WAVE_TO_CHIN, "t.toml").unwrap();
        let (clip, report) = sign.compile(&m, "t.toml").unwrap();
        // 2 × (0.5 + 0.3 + 0.2) + 0.6 return.
        assert!((report.duration - 2.6).abs() < 1e-9, "{}", report.duration);
        assert_eq!(report.hands.len(), 8, "4 keys × 2 hands");
        assert!(clip.matches(&m));
        let rest = rest_pose(&m);
        for (a, b) in clip.frames[0].iter().zip(&rest) {
            assert!((a - b).abs() < 1e-12);
        }
        // At the first touch the thumb tip is on the chin.
        let q = clip.pose(0.5 + 0.3 + 0.1);
        let poses = m.link_poses(&q);
        let gap = (poses[m.link("right_thumb_tip").unwrap()].translation.vector
            - poses[m.link("chin").unwrap()].translation.vector)
            .norm();
        assert!(gap < 0.01, "thumb {gap} m from the chin");
    }

    /// A 4 cm circle in front of the chest: a start, five keys round it, and back.
    fn circle(pass: bool) -> String {
        let mut t = String::from("gloss = \"CIRCLE\"\n");
        for k in 0..=6 {
            let a = std::f64::consts::TAU * k as f64 / 6.0;
            let first = if k == 0 {
                r#"handshape = "B", site = "palm", palm = "left", fingers = "forward", "#
            } else {
                ""
            };
            t += &format!(
                "[[key]]\nname = \"{k}\"\nafter = {}\npass = {}\nright = {{ {first}location = \"neutral\", offset = [0.0, {}, {}] }}\n",
                if k == 0 { 0.6 } else { 0.12 },
                pass && k > 0 && k < 6,
                0.04 * a.sin(),
                0.04 * (a.cos() - 1.0)
            );
        }
        t
    }

    #[test]
    fn passing_keys_are_moved_through_without_stopping() {
        let m = std::sync::Arc::new(Model::signbot());
        let palm = m.hand("right").unwrap().sites["palm"];
        // The palm's slowest speed round the circle (from 0.6 s to 1.32 s), away from
        // its ends, where both ease in and out.
        let slowest = |text: &str| {
            let sign = Sign::from_toml(text, "c.toml").unwrap();
            let (clip, report) = sign.compile(&m, "c.toml").unwrap();
            let at = |t: f64| m.site_position(&palm, &m.link_poses(&clip.pose(t)));
            let dt = 1.0 / 60.0;
            let speeds: Vec<f64> = (45..70)
                .map(|i| (at((i + 1) as f64 * dt) - at(i as f64 * dt)).norm() / dt)
                .collect();
            // Every key still reached, passing or not.
            for h in report.hands.iter().filter(|h| h.side == "right") {
                assert!(h.location_error < 1e-3, "{}: {}", h.key, h.location_error);
            }
            speeds.into_iter().fold(f64::INFINITY, f64::min)
        };
        let (stops, passes) = (slowest(&circle(false)), slowest(&circle(true)));
        assert!(stops < 0.02, "stopping at each key: {stops} m/s");
        assert!(passes > 0.1, "passing: slowest {passes} m/s");
        // The pose at a passing key's time is that key's pose.
        let sign = Sign::from_toml(&circle(true), "c.toml").unwrap();
        let (clip, report) = sign.compile(&m, "c.toml").unwrap();
        let (_, arrive, _) = &report.keys[3];
        let third = Sign::from_toml(&circle(false), "c.toml")
            .unwrap()
            .compile(&m, "c.toml")
            .unwrap()
            .0
            .pose(*arrive);
        let here = clip.pose(*arrive);
        let gap = (m.site_position(&palm, &m.link_poses(&here))
            - m.site_position(&palm, &m.link_poses(&third)))
        .norm();
        assert!(gap < 0.01, "{gap} m off the key the run is halfway through");
        // A passing key cannot be held.
        let held = circle(true).replacen("pass = true", "pass = true\nhold = 0.1", 1);
        let e = Sign::from_toml(&held, "c.toml").unwrap_err().to_string();
        assert!(
            e.contains("key 2 (\"1\"), hold: 0.1 s: a passing key"),
            "{e}"
        );
    }

    #[test]
    fn a_limit_margin_keeps_key_poses_off_the_stops() {
        let m = std::sync::Arc::new(Model::signbot());
        // ABOVE's and SNOW's keys press arm joints to their limits (sign check lists them).
        let text = crate::motion::library::source(std::path::Path::new("/nonexistent"), "above")
            .unwrap()
            .text;
        let at_limit = |text: &str| {
            let sign = Sign::from_toml(text, "a.toml").unwrap();
            let (_, report) = sign.compile(&m, "a.toml").unwrap();
            report.hands.iter().map(|h| h.at_limit.len()).sum::<usize>()
        };
        assert!(at_limit(&text) > 0);
        let kept = format!("limit_margin_deg = 3.0\n{text}");
        assert_eq!(at_limit(&kept), 0);
        let e = Sign::from_toml(&format!("limit_margin_deg = 20.0\n{text}"), "a.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("limit_margin_deg: 20 is not between 0 and 10"),
            "{e}"
        );
    }

    #[test]
    fn minimum_jerk_is_smooth_at_both_ends() {
        assert_eq!(minimum_jerk(0.0), 0.0);
        assert_eq!(minimum_jerk(1.0), 1.0);
        assert!((minimum_jerk(0.5) - 0.5).abs() < 1e-12);
        let h = 1e-6;
        assert!(minimum_jerk(h) / h < 1e-6, "zero speed at the start");
        assert!(
            (1.0 - minimum_jerk(1.0 - h)) / h < 1e-6,
            "zero speed at the end"
        );
    }

    #[test]
    fn errors_name_the_key_and_field() {
        let m = std::sync::Arc::new(Model::signbot());
        let compile = |text: &str| {
            Sign::from_toml(text, "s.toml").and_then(|s| s.compile(&m, "s.toml").map(|_| ()))
        };
        let e = compile(&WAVE_TO_CHIN.replace("\"5\"", "\"Q\""))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.toml: key 1 (\"up\") (pass 1), right.handshape: unknown handshape `Q`"),
            "{e}"
        );
        let e = compile(&WAVE_TO_CHIN.replace("\"chin\"", "\"elbow\""))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("right.location: unknown location `elbow`"),
            "{e}"
        );
        let e =
            compile(&WAVE_TO_CHIN.replace("offset = [0.0, 0.0, 0.0]", "offset = [1.5, 0.0, 0.0]"))
                .unwrap_err()
                .to_string();
        assert!(
            e.contains("key 2 (\"touch\") (pass 1), right.location") && e.contains("cm away"),
            "{e}"
        );
        let e = compile(&WAVE_TO_CHIN.replace("hold = 0.2", "hold = -1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("key 2 (\"touch\"), hold"), "{e}");
        let e = compile(&WAVE_TO_CHIN.replace("hold = 0.2", "hodl = 0.2"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unknown field `hodl`") && e.contains("line"),
            "{e}"
        );
        let e = compile(&WAVE_TO_CHIN.replace("to = \"touch\"", "to = \"nowhere\""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("repeat") && e.contains("nowhere"), "{e}");
        let e = compile(&WAVE_TO_CHIN.replace("palm = \"left\", ", ""))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("right.palm: give palm along with fingers"),
            "{e}"
        );
        let e = compile(&WAVE_TO_CHIN.replace("palm = \"left\"", "palm = \"sideways\""))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("right.palm: unknown direction `sideways`"),
            "{e}"
        );
        let e = compile("gloss = \"X\"\nkey = []\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("at least one [[key]]"), "{e}");
    }
}
