//! Reading a performance back as ASL-LEX codes: from the joints alone (forward kinematics of
//! simulated or recorded positions, not the compiler's keys), which hands move, the dominant
//! handshape at the first hold, the place nearest the hand there, whether the hand touches
//! it, the path's shape and whether it repeats; then a comparison with what ASL-LEX codes.
//!
//! How each is read:
//! - **Holds** are the frames where the dominant palm's speed has a local minimum below a
//!   third of the peaks around it, once the hand has left its rest pose (by 5 cm) and before
//!   it returns. The first hold is the sign's start, the last its end.
//! - **Hands**: two when the other palm also leaves its rest pose, by 10 cm (a robot's
//!   resting arm sags by a few).
//! - **Handshape**: the nearest shape of the library, formed on the same body, by the mean
//!   distance of the fingertips in the hand frame at the first hold (classes that share a
//!   shape, such as K and P, agree).
//! - **Location**: of every body place and every place on the other arm
//!   ([`crate::model::places`]; the other arm only while it holds still, as a base), the one
//!   nearest any of the dominant hand's points (palm, thumb, index and middle tips) at the
//!   first hold (ASL-LEX's minor location is where a sign begins); at the head and body, depth in front of the place counts only beyond 5 cm,
//!   as a hand held in front of the chin is at the chin (a point behind it, inside the body,
//!   which kinematics allow, counts in full), and sideways at the torso only
//!   beyond 6 cm. Farther than 6 cm from every place: in neutral space within 25 cm of the
//!   body's neutral location, else away from the place nearest.
//! - **Contact**: a hand point within 1.5 cm of that place at some frame of the sign, or, the
//!   other hand moving too, of a place or point on it.
//! - **Movement**, from the palm's path between the first and last holds. Repetition: the
//!   path comes back to its start (within 1.5 cm, having left it by 2 cm; for a movement
//!   smaller than that, 40% and 60% of its size) and what follows retraces the first loop
//!   (every point within 1.5 cm of it); or, in place, the handshape (the fingertips' mean
//!   distance in the hand's frame from the first hold's: beyond 2 cm, back within 1 cm) or
//!   the palm's direction (beyond 40°, back within 20°) changes and comes back and changes
//!   again. The shape is read from that loop, or the whole path:
//!   under 2 cm, none; closed (ending within 30% of its size from its start), round (radius
//!   about its centre within 35%) and enclosing half a circle's area or more, circular; a
//!   repeated closed loop is a stroke and its way back, read up to its farthest point; a
//!   path turning back along its main direction (by 1.5 cm or more), back and forth, or Z
//!   where it turns twice and ends at least half its size from its start; otherwise
//!   straight, or curved where it bows from its chord by 15% of it or more.

use crate::model::places::{self, other_side, ARM_PLACES};
use crate::model::Model;
use crate::motion::handform;
use crate::motion::handshape::{self, HANDSHAPES};
use crate::motion::sign::AslLexSource;
use nalgebra::Vector3;
use serde::Serialize;

/// What the motion shows, as ASL-LEX would code it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observed {
    /// Hands that move: 1 or 2.
    pub hands: usize,
    /// The library handshape nearest the dominant hand at the first hold, and the mean
    /// fingertip distance (m) from it.
    pub handshape: (String, f64),
    /// Where the dominant hand first touches, with its distance (m); if it touches nothing,
    /// [`Observed::start`].
    pub place: (String, f64),
    /// The place nearest the dominant hand at the first hold and its distance (m), or
    /// `neutral`, or `away from` the place nearest.
    pub start: (String, f64),
    /// Whether a dominant hand point touched that place.
    pub contact: bool,
    /// `None`, `Straight`, `Curved`, `Circular`, `BackAndForth`, `Z-shaped`, `Other`.
    pub movement: String,
    /// Whether the movement repeats.
    pub repeated: bool,
    /// Frames of the holds found (first hold first).
    pub holds: Vec<usize>,
}

/// One coded parameter against what was observed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Agreement {
    /// `hands`, `handshape`, `location`, `contact`, `movement`, `repetition`.
    pub parameter: &'static str,
    /// As ASL-LEX codes it.
    pub coded: String,
    /// As the motion shows it.
    pub observed: String,
    /// Whether they agree; `None` where the code cannot be checked (see `why`).
    pub agrees: Option<bool>,
    /// Why a parameter is not checked, or what the body cannot do.
    pub note: String,
}

/// A hand point this near a place (m) is at it.
const AT_PLACE: f64 = 0.06;

/// Neutral space: within this distance (m) of the body's neutral location, at no place.
const NEUTRAL_RADIUS: f64 = 0.25;

/// The dominant hand's points that may touch a place.
const POINTS: [&str; 4] = ["palm", "thumb_tip", "index_tip", "middle_tip"];

/// Reads `frames` (joint positions in the model's order, `dt` seconds apart) of a sign
/// performed with the right hand dominant.
pub fn observe(model: &Model, frames: &[Vec<f64>], dt: f64) -> Observed {
    let n = frames.len();
    let poses: Vec<_> = frames.iter().map(|q| model.link_poses(q)).collect();
    let point = |side: &str, name: &str, k: usize| -> Option<Vector3<f64>> {
        let site = model.hand(side)?.sites.get(name)?;
        Some(model.site_position(site, &poses[k]))
    };
    let palm: Vec<Vector3<f64>> = (0..n)
        .map(|k| point("right", "palm", k).unwrap_or_default())
        .collect();
    let moved = |side: &str, by: f64| -> Vec<bool> {
        let start = point(side, "palm", 0).unwrap_or_default();
        (0..n)
            .map(|k| (point(side, "palm", k).unwrap_or_default() - start).norm() > by)
            .collect()
    };
    let right_moved = moved("right", 0.05);
    // 10 cm: a robot's resting arm sags a few centimetres under its servo; a hand that
    // signs comes up from rest by far more.
    let hands = if moved("left", 0.1).iter().any(|&m| m) {
        2
    } else {
        1
    };
    let holds = holds(&palm, &right_moved, dt);
    let first = holds.first().copied().unwrap_or(n / 2);
    let last = holds.last().copied().unwrap_or(first);
    // The handshape as the hand arrives at its first hold (within 1 cm of it), before any
    // change in place (ASL-LEX codes the first shape), or at the hold itself, for fingers
    // that lag behind the arm (a robot's servos): whichever is nearer a shape.
    let arrival = (0..=first)
        .find(|&k| (palm[k] - palm[first]).norm() < 0.01)
        .unwrap_or(first);
    let handshape = [arrival, first]
        .map(|k| nearest_handshape(model, &frames[k]))
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("two frames");
    // The other hand is a place only while it holds still as a base; a hand that moves
    // with the dominant one (a symmetrical sign) is not where the sign is made.
    let left_palm: Vec<Vector3<f64>> = (first..=last)
        .filter_map(|k| point("left", "palm", k))
        .collect();
    let base = left_palm.iter().all(|p| (p - left_palm[0]).norm() < 0.02);
    // Contact (ASL-LEX: the hand touches the body or the other hand at some point): a
    // frame of the sign (first to last hold) with a hand point on a place, or on the other
    // hand (its places while it is a still base; any of its points while it moves too).
    let touching = |k: usize, target: &str| -> Option<f64> {
        let at = places::place(model, target, "right", &poses[k]).ok()?;
        POINTS
            .iter()
            .filter_map(|p| point("right", p, k))
            .map(|p| {
                let d = p - at;
                surface_distance(target, &d, d.x.abs())
            })
            .reduce(f64::min)
            .filter(|&d| d < 0.015)
    };
    let hands_touch = |k: usize| {
        POINTS.iter().filter_map(|p| point("right", p, k)).any(|a| {
            POINTS
                .iter()
                .filter_map(|p| point("left", p, k))
                .any(|b| (a - b).norm() < 0.015)
        })
    };
    let targets = candidate_places(model, true);
    let touched = |k: usize| -> Option<(String, f64)> {
        targets
            .iter()
            .filter_map(|t| Some((t.clone(), touching(k, t)?)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    };
    let contact = (first..=last).any(|k| touched(k).is_some() || (!base && hands_touch(k)));
    // A place on the other hand is where the sign is made only while that hand is a base.
    let touched_place = |k: usize| touched(k).filter(|(p, _)| base || !p.starts_with("other_"));
    // The first touch, read where it settles: from the first frame in contact on while the
    // hand comes closer. A hand coming in touches first with whichever point leads (the
    // index tip above the lips), and settles on the place it was aimed at; one that then
    // slides on (TELL, from under the chin out past the chest) has already been read.
    let first_touch = (first..=last)
        .find_map(|k| Some((k, touched_place(k)?)))
        .map(|(k0, mut at)| {
            for next in (k0 + 1..=last).map_while(touched_place) {
                if next.1 > at.1 {
                    break;
                }
                at = next;
            }
            at
        });
    // Where the hand begins: the place nearest it at its first hold, or neutral space, or
    // away from the place nearest (ASL-LEX's `…Away` codes: a sign begins off the head,
    // body or hand, and may then go to touch it).
    let start = {
        let dominant: Vec<(&str, Vector3<f64>)> = POINTS
            .iter()
            .filter_map(|p| Some((*p, point("right", p, first)?)))
            .collect();
        let near = nearest_place(model, &poses[first], &dominant, base);
        let in_neutral = places::place(model, "neutral", "right", &poses[first])
            .is_ok_and(|n| (palm[first] - n).norm() < NEUTRAL_RADIUS);
        if near.1 < AT_PLACE {
            near
        } else if in_neutral {
            ("neutral".into(), near.1)
        } else {
            (format!("away from {}", near.0), near.1)
        }
    };
    // The place: where the hand first touches, else where it begins (ASL-LEX's first minor
    // location is where a sign is made; a second one, where it goes).
    let place = first_touch.unwrap_or_else(|| start.clone());
    let (movement, path_repeats) = movement(&palm[first..=last], dt);
    // What repeats in place: the handshape (the fingertips in the hand's frame) or the palm's
    // direction (a wrist twist) going from the first hold's and back, and again.
    let tips: Vec<Vec<Option<Vector3<f64>>>> = match model.hand("right") {
        Some(hand) => (first..=last)
            .map(|k| handform::hand_tips(model, hand, &frames[k]))
            .collect(),
        None => Vec::new(),
    };
    let shape_change: Vec<f64> = tips
        .iter()
        .map(|t| {
            let d: Vec<f64> = t
                .iter()
                .zip(&tips[0])
                .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).norm()))
                .collect();
            d.iter().sum::<f64>() / d.len().max(1) as f64
        })
        .collect();
    let palms: Vec<Vector3<f64>> = (first..=last)
        .map(|k| crate::motion::sign::hand_directions(model, "right", &frames[k]).0)
        .collect();
    let turn: Vec<f64> = palms.iter().map(|p| p.angle(&palms[0])).collect();
    let local_repeats = goes_and_comes_back_twice(&shape_change, LOCAL_SHAPE.0, LOCAL_SHAPE.1)
        || goes_and_comes_back_twice(&turn, LOCAL_TURN.0, LOCAL_TURN.1);
    let repeated = path_repeats || local_repeats;
    Observed {
        hands,
        handshape,
        place,
        start,
        contact,
        movement,
        repeated,
        holds,
    }
}

/// A handshape change: the fingertips' mean distance (m) from the first hold's leaves by
/// this much, and comes back within this.
const LOCAL_SHAPE: (f64, f64) = (0.02, 0.01);

/// A wrist twist: the palm turns from its direction at the first hold by this much (rad),
/// and comes back within this.
const LOCAL_TURN: (f64, f64) = (0.7, 0.35);

/// Whether `x` (a distance from the start) goes beyond `leave`, comes back under `back`, and
/// goes beyond `leave` again.
fn goes_and_comes_back_twice(x: &[f64], leave: f64, back: f64) -> bool {
    let mut phase = 0;
    for &v in x {
        match phase {
            0 | 2 if v > leave => phase += 1,
            1 if v < back => phase = 2,
            3 => return true,
            _ => {}
        }
    }
    phase == 3
}

/// Frames where the palm (positions `p`, `dt` apart) stops while away from rest.
fn holds(p: &[Vector3<f64>], away: &[bool], dt: f64) -> Vec<usize> {
    let n = p.len();
    if n < 3 {
        return Vec::new();
    }
    // Speed, smoothed over ±2 frames.
    let raw: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (p[b] - p[a]).norm() / (dt * (b - a) as f64)
        })
        .collect();
    let speed: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(2), (k + 2).min(n - 1));
            raw[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
        })
        .collect();
    let mut out = Vec::new();
    let mut k = 1;
    while k + 1 < n {
        if !away[k] {
            k += 1;
            continue;
        }
        // A local minimum, or the start of a flat run (a hold): take the run's first frame,
        // where the hand has just arrived (a handshape may change in place after it).
        let mut end = k;
        while end + 1 < n && (speed[end + 1] - speed[k]).abs() < 1e-4 {
            end += 1;
        }
        let before = speed[k - 1];
        let after = speed.get(end + 1).copied().unwrap_or(speed[end]);
        if speed[k] <= before && speed[k] <= after {
            // Deep enough: under a third of the highest speed on either side before the
            // next minimum.
            let left = speed[..k]
                .iter()
                .rev()
                .take(60)
                .fold(0.0_f64, |m, &v| m.max(v));
            let right = speed[end..].iter().take(60).fold(0.0_f64, |m, &v| m.max(v));
            if speed[k] < left.min(right) / 3.0 || speed[k] < 0.01 {
                out.push(k);
            }
        }
        k = end + 1;
    }
    out
}

/// The library shape nearest the right hand in pose `q`, by mean fingertip distance in the
/// hand frame.
fn nearest_handshape(model: &Model, q: &[f64]) -> (String, f64) {
    let Some(hand) = model.hand("right") else {
        return ("-".into(), f64::INFINITY);
    };
    let tips_of = |q: &[f64]| handform::hand_tips(model, hand, q);
    let here = tips_of(q);
    let mut best = ("-".to_owned(), f64::INFINITY);
    for shape in &HANDSHAPES {
        let mut qs = q.to_vec();
        for (d, v) in handform::form(shape, model, "right").joints {
            qs[d] = v;
        }
        let there = tips_of(&qs);
        let d: Vec<f64> = here
            .iter()
            .zip(&there)
            .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).norm()))
            .collect();
        let mean = d.iter().sum::<f64>() / d.len().max(1) as f64;
        if mean < best.1 {
            best = (shape.name.to_owned(), mean);
        }
    }
    best
}

/// The place nearest any of the hand `points`, with its distance (depth in front of a body
/// place counting only beyond 5 cm); places on the other arm only if `other_arm`.
fn nearest_place(
    model: &Model,
    poses: &[nalgebra::Isometry3<f64>],
    points: &[(&str, Vector3<f64>)],
    other_arm: bool,
) -> (String, f64) {
    let mut best = ("neutral".to_owned(), f64::INFINITY);
    for c in candidate_places(model, other_arm) {
        let Ok(at) = places::place(model, &c, "right", poses) else {
            continue;
        };
        for (_, p) in points {
            let d = p - at;
            // In front of a place by up to 5 cm is at it; behind it (inside the body,
            // which the kinematics allow) is not.
            let depth = if d.x < 0.0 {
                -d.x
            } else {
                (d.x - 0.05).max(0.0)
            };
            let dist = surface_distance(&c, &d, depth);
            if dist < best.1 {
                best = (c.clone(), dist);
            }
        }
    }
    best
}

/// The places a hand may be at: the body's (neutral space is a volume, not a place: a hand
/// near no place is in it, or away from the place nearest outside it), and those on the
/// other arm if `other_arm`.
fn candidate_places(model: &Model, other_arm: bool) -> Vec<String> {
    let mut out: Vec<String> = places::names(model)
        .into_iter()
        .filter(|n| n != "shoulder" && n != "neutral")
        .collect();
    if other_arm && model.hand(other_side("right")).is_some() {
        out.extend(ARM_PLACES.iter().map(|p| format!("other_{p}")));
    }
    out
}

/// Torso places this wide either side (m) count as one place: a hand on the chest is at the
/// chest whether at the sternum or beside it, as both hands are in a symmetrical sign.
const TORSO_HALF_WIDTH: f64 = 0.06;

/// The distance of a point `d` away from place `place`, its depth (forward) counting as
/// `depth`, and sideways at the torso only beyond [`TORSO_HALF_WIDTH`].
fn surface_distance(place: &str, d: &Vector3<f64>, depth: f64) -> f64 {
    if place.starts_with("other_") || place == "neutral" {
        return d.norm();
    }
    let side = if places::region(place) == places::Region::Torso && places::on_midline(place) {
        (d.y.abs() - TORSO_HALF_WIDTH).max(0.0)
    } else {
        d.y
    };
    (side * side + d.z * d.z + depth * depth).sqrt()
}

/// The movement's shape and whether it repeats, from the palm's `path` between the first
/// and last holds (frames `dt` apart).
fn movement(path: &[Vector3<f64>], dt: f64) -> (String, bool) {
    if spread(path) < 0.005 {
        return ("None".into(), false);
    }
    // Repetition: the path comes back to where it started (within 1.5 cm, having left it
    // by 2 cm) and each later loop retraces the first (every point within 1.5 cm of it).
    // A small local movement (under the 2 cm of a path) repeats too: leaving and coming
    // back are measured against the movement's size.
    let size = spread(path);
    let (leave, back) = (0.02_f64.min(0.6 * size), 0.015_f64.min(0.4 * size));
    let mut cuts = Vec::new();
    let (mut away, mut best) = (false, None::<(usize, f64)>);
    for (k, p) in path.iter().enumerate() {
        let d = (p - path[0]).norm();
        if d > leave {
            if let Some((at, _)) = best.take() {
                cuts.push(at);
            }
            away = true;
        } else if away && d < back && best.is_none_or(|(_, b)| d < b) {
            best = Some((k, d));
        }
    }
    if let Some((at, _)) = best {
        cuts.push(at);
    }
    let first_loop = &path[..=cuts.first().copied().unwrap_or(path.len() - 1)];
    let later = match cuts.first() {
        Some(&c) if c + 1 < path.len() => &path[c..],
        _ => &path[..0],
    };
    let retraces = !later.is_empty()
        && spread(later) > leave
        && later.iter().all(|p| {
            first_loop
                .iter()
                .map(|q| (p - q).norm())
                .fold(f64::INFINITY, f64::min)
                < 0.015
        });
    let _ = dt;
    if retraces {
        (shape(first_loop, true), true)
    } else {
        (shape(path, false), false)
    }
}

/// The largest distance of any of `points` from the first.
fn spread(points: &[Vector3<f64>]) -> f64 {
    points
        .iter()
        .map(|p| (p - points[0]).norm())
        .fold(0.0, f64::max)
}

/// The shape of one period of a path (the whole path if it does not repeat).
fn shape(path: &[Vector3<f64>], repeats: bool) -> String {
    let size = spread(path);
    if path.len() < 3 || size < 0.02 {
        return "None".into();
    }
    let net = (path[path.len() - 1] - path[0]).norm();
    let closed = net < 0.3 * size;
    let centre = path.iter().sum::<Vector3<f64>>() / path.len() as f64;
    let radii: Vec<f64> = path.iter().map(|p| (p - centre).norm()).collect();
    let mean = radii.iter().sum::<f64>() / radii.len() as f64;
    let sd = (radii.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / radii.len() as f64).sqrt();
    let mut area = Vector3::zeros();
    for w in path.windows(2) {
        area += (w[0] - centre).cross(&(w[1] - centre)) / 2.0;
    }
    // A circle: closed, round (radius within 35%) and enclosing at least half a circle.
    if closed && sd < 0.35 * mean && area.norm() > 0.5 * std::f64::consts::PI * mean * mean {
        return "Circular".into();
    }
    if closed && repeats {
        // A repeated stroke and its way back: the stroke is the way out, to the point
        // farthest from the start.
        let far = (0..path.len())
            .max_by(|&a, &b| {
                (path[a] - path[0])
                    .norm()
                    .total_cmp(&(path[b] - path[0]).norm())
            })
            .unwrap_or(path.len() - 1);
        return stroke(&path[..=far.max(2).min(path.len() - 1)]);
    }
    // Turning back along the path's main direction: each swing of at least 1.5 cm.
    let axis = principal_axis(path, &centre);
    let along: Vec<f64> = path.iter().map(|p| (p - centre).dot(&axis)).collect();
    let turns = turns(&along, 0.015);
    if turns >= 2 && net >= 0.5 * size {
        return "Z-shaped".into();
    }
    if turns >= 1 {
        return "BackAndForth".into();
    }
    stroke(path)
}

/// Straight, or curved where the path bows from its chord by 15% of it or more.
fn stroke(path: &[Vector3<f64>]) -> String {
    let chord = path[path.len() - 1] - path[0];
    let bow = path
        .iter()
        .map(|p| {
            let v = p - path[0];
            (v - chord * (v.dot(&chord) / chord.norm_squared().max(1e-12))).norm()
        })
        .fold(0.0, f64::max);
    if bow < 0.15 * chord.norm() {
        "Straight"
    } else {
        "Curved"
    }
    .into()
}

/// The direction the points spread most along (power iteration on their covariance).
fn principal_axis(points: &[Vector3<f64>], centre: &Vector3<f64>) -> Vector3<f64> {
    let mut cov = nalgebra::Matrix3::zeros();
    for p in points {
        let d = p - centre;
        cov += d * d.transpose();
    }
    let mut v = Vector3::new(0.577, 0.577, 0.577);
    for _ in 0..50 {
        let w = cov * v;
        if w.norm() < 1e-15 {
            break;
        }
        v = w.normalize();
    }
    v
}

/// How many times `x` turns back after moving at least `min` one way (and at least `min`
/// back).
fn turns(x: &[f64], min: f64) -> usize {
    let (mut lo, mut hi) = (x[0], x[0]);
    let (mut dir, mut extreme, mut count) = (0_i8, x[0], 0);
    for &v in x {
        match dir {
            0 => {
                lo = lo.min(v);
                hi = hi.max(v);
                if v - lo >= min {
                    (dir, extreme) = (1, v);
                } else if hi - v >= min {
                    (dir, extreme) = (-1, v);
                }
            }
            1 if v > extreme => extreme = v,
            1 if extreme - v >= min => (dir, extreme, count) = (-1, v, count + 1),
            -1 if v < extreme => extreme = v,
            -1 if v - extreme >= min => (dir, extreme, count) = (1, v, count + 1),
            _ => {}
        }
    }
    count
}

/// Compares what was observed with the codes of the sign's first morpheme.
pub fn compare(observed: &Observed, codes: &AslLexSource, model: &Model) -> Vec<Agreement> {
    let Some(m) = codes.morpheme.first() else {
        return Vec::new();
    };
    let get = |k: &str| m.get(k).map(String::as_str).unwrap_or("NA");
    let compound = codes.morpheme.len() > 1;
    let mut out = Vec::new();
    let mut add = |parameter, coded: String, observed: String, agrees: Option<bool>, note: &str| {
        out.push(Agreement {
            parameter,
            coded,
            observed,
            agrees,
            note: note.to_owned(),
        })
    };
    // Over every morpheme: a compound moves both hands if any part does. A one-handed sign
    // on the other hand or arm moves that hand too (it is the base).
    let any = |k: &str, f: &dyn Fn(&str) -> bool| {
        codes
            .morpheme
            .iter()
            .any(|m| f(m.get(k).map(String::as_str).unwrap_or("NA")))
    };
    let two = any("SignType", &|t| !matches!(t, "OneHanded" | "NA" | ""));
    let on_arm = any("MajorLocation", &|l| matches!(l, "Hand" | "Arm"));
    let want_hands = if two || on_arm { 2 } else { 1 };
    add(
        "hands",
        format!(
            "{} ({}{})",
            want_hands,
            get("SignType"),
            if compound { ", compound" } else { "" }
        ),
        observed.hands.to_string(),
        Some(observed.hands == want_hands),
        if on_arm && !two {
            "one-handed on the other hand: that hand moves to be the base"
        } else {
            ""
        },
    );
    let coded_shape = get("Handshape");
    let same_shape = match (
        handshape::find(coded_shape),
        handshape::find(&observed.handshape.0),
    ) {
        (Some(a), Some(b)) => a.name == b.name,
        _ => false,
    };
    let missing = handshape::find(coded_shape)
        .map(|h| handform::form(h, model, "right").missing)
        .unwrap_or_default();
    add(
        "handshape",
        coded_shape.to_owned(),
        format!(
            "{} ({:.1} mm)",
            observed.handshape.0,
            observed.handshape.1 * 1000.0
        ),
        Some(same_shape),
        &if missing.is_empty() {
            String::new()
        } else {
            format!("this hand has no {} finger", missing.join(", "))
        },
    );
    let minor = get("MinorLocation");
    let (coded_place, coded_region) =
        match crate::motion::asllex::place_of(minor, get("MajorLocation")) {
            Some((place, away)) => (place.to_owned(), away),
            None => (String::new(), false),
        };
    // An `…Away` code says where the sign begins (off the head, body or hand; it may then
    // touch its second location); any other, where the hand is or first touches.
    let seen = if coded_region {
        &observed.start
    } else {
        &observed.place
    };
    let loc_agrees = if minor == "Other" {
        None
    } else if coded_region {
        // In front of the head, body or other hand: off every place, in that region or
        // in neutral space.
        let away_from = seen.0.strip_prefix("away from ");
        Some(
            seen.0 == "neutral"
                || away_from.is_some_and(|p| places::region(p) == places::region(&coded_place)),
        )
    } else {
        Some(seen.0 == coded_place)
    };
    add(
        "location",
        format!("{minor} ({coded_place})"),
        format!("{} ({:.0} mm)", seen.0, seen.1 * 1000.0),
        loc_agrees,
        if minor == "Other" {
            "ASL-LEX codes `Other`: no place to compare"
        } else {
            ""
        },
    );
    let contact = get("Contact") == "1";
    add(
        "contact",
        get("Contact").to_owned(),
        u8::from(observed.contact).to_string(),
        Some(observed.contact == contact),
        "",
    );
    let movement = get("Movement");
    let checkable = !compound && !matches!(movement, "Other" | "X-shaped" | "NA");
    add(
        "movement",
        movement.to_owned(),
        observed.movement.clone(),
        checkable.then(|| observed.movement == movement),
        if compound {
            "a compound: the path holds every morpheme's movement"
        } else if !checkable {
            "not read from the path"
        } else {
            ""
        },
    );
    let repeated = get("RepeatedMovement") == "1";
    add(
        "repetition",
        get("RepeatedMovement").to_owned(),
        u8::from(observed.repeated).to_string(),
        (!compound).then_some(observed.repeated == repeated),
        if compound {
            "a compound: the path holds every morpheme's movement"
        } else {
            ""
        },
    );
    out
}

/// A sign performed once in simulation by retargeting, and read back.
#[derive(Clone, Debug, Serialize)]
pub struct Checked {
    /// What the motion shows.
    pub observed: Observed,
    /// Each coded parameter against it.
    pub agreements: Vec<Agreement>,
    /// Retargeting's mean reward per step × 2000 (the paper's score scale) over the pass.
    pub score: f64,
}

/// Plays `clip` once through the simulator by retargeting (the node's controller without a
/// policy), reads the simulated joints back, and compares them with `codes`.
pub fn check(
    model: &std::sync::Arc<Model>,
    config: &crate::config::Config,
    clip: &crate::motion::Clip,
    codes: &AslLexSource,
) -> Result<Checked, super::ImitationError> {
    let mut sim = crate::sim::Sim::new(model, &config.sim)?;
    let reward = super::Reward::new(model, &config.reward)?;
    let steps = ((clip.duration() / sim.dt()).round() as usize).max(1);
    // The joints at 60 Hz (every 4th step at the default 240 Hz) are plenty for a path.
    let every = ((1.0 / 60.0) / sim.dt()).round().max(1.0) as usize;
    let mut frames = vec![clip.pose(0.0)];
    let mut ctl = super::Retarget::for_body(&config.retarget, model);
    let eval = super::evaluate_traced(&mut sim, clip, &mut ctl, &reward, steps, &mut |k, _, s| {
        if (k + 1) % every == 0 {
            frames.push(s.positions().to_vec());
        }
    })?;
    let observed = observe(model, &frames, sim.dt() * every as f64);
    let agreements = compare(&observed, codes, model);
    Ok(Checked {
        observed,
        agreements,
        score: eval.score / eval.steps as f64 * 2000.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A path at 60 Hz through `points`, each leg `legs` frames, easing in and out.
    fn path_through(points: &[[f64; 3]], legs: usize) -> Vec<Vector3<f64>> {
        let mut out = vec![Vector3::from(points[0])];
        for w in points.windows(2) {
            let (a, b) = (Vector3::from(w[0]), Vector3::from(w[1]));
            for i in 1..=legs {
                let s = crate::motion::sign::minimum_jerk(i as f64 / legs as f64);
                out.push(a + (b - a) * s);
            }
        }
        out
    }

    fn circle(turns: usize) -> Vec<Vector3<f64>> {
        (0..=36 * turns)
            .map(|k| {
                let a = TAU * k as f64 / 36.0;
                Vector3::new(0.0, 0.04 * a.sin(), 0.04 * (a.cos() - 1.0))
            })
            .collect()
    }

    #[test]
    fn paths_read_as_the_movements_they_are() {
        let dt = 1.0 / 60.0;
        let read = |p: &[Vector3<f64>]| {
            let (m, r) = movement(p, dt);
            (m, r)
        };
        let (off, on) = ([0.04, 0.0, 0.0], [0.0, 0.0, 0.0]);
        for (what, path, want) in [
            ("still", path_through(&[on, on], 10), ("None", false)),
            (
                "a stroke",
                path_through(&[on, [0.0, 0.0, -0.1]], 12),
                ("Straight", false),
            ),
            (
                "a tap twice",
                path_through(&[off, on, off, on], 12),
                ("Straight", true),
            ),
            (
                "an arc",
                path_through(&[on, [0.0, -0.04, -0.04], [0.0, 0.0, -0.08]], 12),
                ("Curved", false),
            ),
            ("a circle", circle(1), ("Circular", false)),
            ("a circle twice", circle(2), ("Circular", true)),
            (
                "side to side",
                path_through(&[on, [0.0, -0.04, 0.0], [0.0, 0.04, 0.0], on], 12),
                ("BackAndForth", false),
            ),
            (
                "a Z",
                path_through(
                    &[
                        [0.0, 0.04, 0.0],
                        [0.0, -0.04, 0.0],
                        [0.0, 0.04, -0.04],
                        [0.0, -0.04, -0.04],
                    ],
                    12,
                ),
                ("Z-shaped", false),
            ),
            (
                "a small nod twice",
                path_through(&[on, [0.015, 0.0, 0.0], on, [0.015, 0.0, 0.0], on], 8),
                ("None", true),
            ),
        ] {
            let (m, r) = read(&path);
            assert_eq!((m.as_str(), r), want, "{what}");
        }
    }

    #[test]
    fn turning_back_is_counted_once_per_swing() {
        assert_eq!(turns(&[0.0, 0.01, 0.02, 0.03], 0.015), 0);
        assert_eq!(turns(&[0.0, 0.03, 0.0], 0.015), 1);
        assert_eq!(turns(&[0.0, -0.04, 0.04, 0.0], 0.015), 2);
        // Wobbles under the swing do not count.
        assert_eq!(turns(&[0.0, 0.01, 0.0, 0.01, 0.0], 0.015), 0);
    }
}
