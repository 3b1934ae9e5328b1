//! Forming a handshape on any hand. Handshapes are written as joint angles of signbot's own
//! hand; a body whose hand joints carry those names takes them as they are. Any other hand
//! forms the closest shape it can by fingertip positions, as dex-retargeting's position and
//! vector optimisers do: the shape is posed on signbot's hand, its fingertips (and the
//! vectors from the thumb tip to each fingertip, so pinches stay closed) are taken in the hand
//! frame and scaled to the target hand's size, and the target hand's finger joints are
//! fitted to them by damped least squares within the joint limits, coupled joints following
//! their leaders. Fingers the target hand lacks are reported, never faked.

use super::handshape::{Finger, Handshape};
use crate::model::{Hand, Model, FINGERS};
use nalgebra::{DMatrix, DVector, Point3, Vector3};

/// A handshape as one hand forms it.
#[derive(Clone, Debug, PartialEq)]
pub struct Formed {
    /// Joint targets: (DoF index, value).
    pub joints: Vec<(usize, f64)>,
    /// Largest distance (m) between a fingertip and where the shape, scaled to this hand,
    /// puts it; 0 where the shape's joint angles are taken as they are.
    pub tip_error: f64,
    /// Fingers the shape extends that this hand does not have.
    pub missing: Vec<&'static str>,
}

/// A finger counts as extended (so its absence changes the shape) when its two base
/// flexions together stay under this (rad); a fist curls them to about 3.2.
const EXTENDED: f64 = 1.5;

/// Thumb-to-fingertip vectors shorter than this (m) on signbot's hand are pinches, weighted
/// up so the fitted thumb meets the finger.
const PINCH: f64 = 0.03;

/// The joint of signbot's hand that a finger part of a handshape sets.
fn signbot_joint(side: &str, finger: &str, part: &str) -> String {
    let part = match (finger, part) {
        ("thumb", "spread") => "opposition",
        (_, "spread") => "abduction",
        (_, p) => p,
    };
    format!("{side}_{finger}_{part}_joint")
}

/// Forms `shape` on the `side` hand of `model`.
pub fn form(shape: &Handshape, model: &Model, side: &str) -> Formed {
    let parts = ["spread", "prox", "inter", "dist"];
    let named: Option<Vec<(usize, f64)>> = FINGERS
        .iter()
        .zip(&shape.fingers)
        .flat_map(|(finger, v)| {
            let values = [v.spread, v.prox, v.inter, v.dist];
            parts.iter().zip(values).map(move |(p, x)| (*finger, *p, x))
        })
        .map(|(finger, part, x)| {
            let d = model.dof(&signbot_joint(side, finger, part)).ok()?;
            Some((d, model.dofs()[d].clamp(x)))
        })
        .collect();
    if let Some(joints) = named {
        return Formed {
            joints,
            tip_error: 0.0,
            missing: Vec::new(),
        };
    }
    match model.hand(side) {
        Some(hand) if !hand.fingers.is_empty() => fitted(shape, model, side, hand),
        _ => Formed {
            joints: Vec::new(),
            tip_error: f64::INFINITY,
            missing: FINGERS.to_vec(),
        },
    }
}

/// Fingertips (in [`FINGERS`] order, `None` where absent) in the hand frame of `side`,
/// relative to the wrist site, with the hand at `q`.
fn tips(model: &Model, hand: &Hand, q: &[f64]) -> Vec<Option<Vector3<f64>>> {
    let poses = model.link_poses(q);
    let wrist = hand.sites.get("wrist");
    let (frame_link, origin) = match wrist {
        Some(w) => (poses[w.link], w.offset),
        None => (nalgebra::Isometry3::identity(), Vector3::zeros()),
    };
    FINGERS
        .iter()
        .map(|f| {
            let site = hand.sites.get(&format!("{f}_tip"))?;
            let world = poses[site.link] * Point3::from(site.offset);
            let local = frame_link.inverse_transform_point(&world).coords - origin;
            Some(hand.frame.inverse_transform_vector(&local))
        })
        .collect()
}

/// The fingertips of `hand` in its hand frame (relative to the wrist site), in [`FINGERS`]
/// order, `None` where the hand has none, with the body at `q`.
pub fn hand_tips(model: &Model, hand: &Hand, q: &[f64]) -> Vec<Option<Vector3<f64>>> {
    tips(model, hand, q)
}

/// Mean length of the non-thumb fingers both hands have, straight (zero pose).
fn finger_length(model: &Model, hand: &Hand, present: &[bool]) -> f64 {
    let t = tips(model, hand, &model.zero_pose());
    let lengths: Vec<f64> = (1..5)
        .filter(|&i| present[i])
        .filter_map(|i| t[i].map(|v| v.norm()))
        .collect();
    lengths.iter().sum::<f64>() / lengths.len().max(1) as f64
}

/// Forms on the `side` hand of `model` the hand of signbot's pose `reference` (a frame of a
/// clip on signbot's body), starting the fit from `start` (the previous frame's result), or
/// from two starts when there is none.
pub fn follow(reference: &[f64], model: &Model, side: &str, start: Option<&Formed>) -> Formed {
    let Some(hand) = model.hand(side).filter(|h| !h.fingers.is_empty()) else {
        return Formed {
            joints: Vec::new(),
            tip_error: f64::INFINITY,
            missing: FINGERS.to_vec(),
        };
    };
    let r = Model::signbot_shared();
    let flexion = |finger: &str| -> f64 {
        ["prox", "inter"]
            .iter()
            .filter_map(|p| r.dof(&signbot_joint(side, finger, p)).ok())
            .map(|d| reference[d])
            .sum()
    };
    let missing = FINGERS
        .iter()
        .filter(|f| hand.finger(f).is_none() && (**f == "thumb" || flexion(f) < EXTENDED))
        .copied()
        .collect();
    fit_to(model, side, hand, reference, start, missing)
}

/// [`fit`], remembered per body (by its digest), side and shape: a lexicon forms the same
/// few dozen shapes thousands of times, and a fit takes about a millisecond.
fn fitted(shape: &Handshape, model: &Model, side: &str, hand: &Hand) -> Formed {
    type Key = (String, String, &'static str, [[u64; 4]; 5]);
    static FITS: std::sync::OnceLock<std::sync::Mutex<std::collections::HashMap<Key, Formed>>> =
        std::sync::OnceLock::new();
    // The shape's values are part of the key: two shapes may share a name (a sign's own).
    let values = shape
        .fingers
        .map(|f| [f.spread, f.prox, f.inter, f.dist].map(f64::to_bits));
    let key = (
        model.digest().to_owned(),
        side.to_owned(),
        shape.name,
        values,
    );
    let cache = FITS.get_or_init(Default::default);
    if let Some(f) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
        return f.clone();
    }
    let f = fit(shape, model, side, hand);
    cache
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(key, f.clone());
    f
}

/// The fit for a hand without signbot's joints.
fn fit(shape: &Handshape, model: &Model, side: &str, hand: &Hand) -> Formed {
    let missing: Vec<&'static str> = FINGERS
        .iter()
        .zip(&shape.fingers)
        .filter(|(name, f)| hand.finger(name).is_none() && (**name == "thumb" || extended(f)))
        .map(|(name, _)| *name)
        .collect();
    let r = Model::signbot_shared();
    let mut q_ref = r.zero_pose();
    shape.apply(r, side, &mut q_ref);
    fit_to(model, side, hand, &q_ref, None, missing)
}

fn extended(f: &Finger) -> bool {
    f.prox + f.inter < EXTENDED
}

/// Fits `hand` to the fingertips of signbot's hand of `side` in pose `q_ref`.
fn fit_to(
    model: &Model,
    side: &str,
    hand: &Hand,
    q_ref: &[f64],
    start: Option<&Formed>,
    missing: Vec<&'static str>,
) -> Formed {
    let reference_model = Model::signbot_shared();
    let reference_hand = reference_model
        .hand(side)
        .expect("signbot's body has both hands");
    let present: Vec<bool> = FINGERS.iter().map(|f| hand.finger(f).is_some()).collect();
    let scale = finger_length(model, hand, &present)
        / finger_length(reference_model, reference_hand, &present);
    let targets: Vec<Option<Vector3<f64>>> = tips(reference_model, reference_hand, q_ref)
        .into_iter()
        .zip(&present)
        .map(|(t, here)| t.filter(|_| *here).map(|t| t * scale))
        .collect();
    let problem = Problem::new(model, hand, targets);
    let best = match start {
        Some(f) => {
            let x: Vec<f64> = problem
                .free
                .iter()
                .map(|d| f.joints.iter().find(|j| j.0 == *d).map_or(0.0, |j| j.1))
                .collect();
            problem.refine(x)
        }
        None => problem.solve(),
    };
    let q = problem.pose(&best);
    let achieved = tips(model, hand, &q);
    let tip_error = achieved
        .iter()
        .zip(&problem.targets)
        .filter_map(|(a, t)| Some((a.as_ref()? - t.as_ref()?).norm()))
        .fold(0.0, f64::max);
    Formed {
        joints: problem.dofs.iter().map(|&d| (d, q[d])).collect(),
        tip_error,
        missing,
    }
}

/// The least-squares fit of one hand's finger joints to target fingertips.
struct Problem<'a> {
    model: &'a Model,
    hand: &'a Hand,
    targets: Vec<Option<Vector3<f64>>>,
    /// Every finger DoF of the hand map.
    dofs: Vec<usize>,
    /// The ones fitted (no follower).
    free: Vec<usize>,
}

impl<'a> Problem<'a> {
    fn new(model: &'a Model, hand: &'a Hand, targets: Vec<Option<Vector3<f64>>>) -> Self {
        let dofs: Vec<usize> = hand.fingers.iter().flat_map(|(_, d)| d.clone()).collect();
        let free = dofs
            .iter()
            .copied()
            .filter(|d| !hand.couplings.iter().any(|c| c.0 == *d))
            .collect();
        Problem {
            model,
            hand,
            targets,
            dofs,
            free,
        }
    }

    /// The whole-body pose (zero elsewhere) for free values `x`, followers set and every
    /// value within its limits.
    fn pose(&self, x: &[f64]) -> Vec<f64> {
        let dofs = self.model.dofs();
        let mut q = self.model.zero_pose();
        for (&d, &v) in self.free.iter().zip(x) {
            q[d] = dofs[d].clamp(v);
        }
        for &(follower, leader, ratio) in &self.hand.couplings {
            q[follower] = dofs[follower].clamp(ratio * q[leader]);
        }
        q
    }

    /// Fingertip errors, then thumb-to-finger vector errors (pinches weighted up).
    fn residuals(&self, x: &[f64]) -> Vec<f64> {
        let at = tips(self.model, self.hand, &self.pose(x));
        let mut r = Vec::with_capacity(27);
        for (a, t) in at.iter().zip(&self.targets) {
            if let (Some(a), Some(t)) = (a, t) {
                r.extend((a - t).iter());
            }
        }
        if let (Some(a0), Some(t0)) = (at[0], self.targets[0]) {
            for (a, t) in at.iter().zip(&self.targets).skip(1) {
                if let (Some(a), Some(t)) = (a, t) {
                    let want = t - t0;
                    let w = if want.norm() < PINCH { 3.0 } else { 1.0 };
                    r.extend(((a - a0) - want).iter().map(|e| e * w));
                }
            }
        }
        r
    }

    fn cost(&self, x: &[f64]) -> f64 {
        self.residuals(x).iter().map(|e| e * e).sum()
    }

    /// The best of two starts (open hand, mid-range), each refined by Levenberg–Marquardt.
    fn solve(&self) -> Vec<f64> {
        let dofs = self.model.dofs();
        let open: Vec<f64> = self.free.iter().map(|&d| dofs[d].clamp(0.0)).collect();
        let mid: Vec<f64> = self
            .free
            .iter()
            .map(|&d| 0.5 * (dofs[d].lower + dofs[d].upper))
            .collect();
        [open, mid]
            .into_iter()
            .map(|x| self.refine(x))
            .min_by(|a, b| self.cost(a).total_cmp(&self.cost(b)))
            .expect("two starts")
    }

    fn refine(&self, mut x: Vec<f64>) -> Vec<f64> {
        let dofs = self.model.dofs();
        let clamp = |x: &mut Vec<f64>| {
            for (v, &d) in x.iter_mut().zip(&self.free) {
                *v = dofs[d].clamp(*v);
            }
        };
        let n = x.len();
        let mut lambda = 1e-3;
        let mut r = self.residuals(&x);
        let mut cost: f64 = r.iter().map(|e| e * e).sum();
        for _ in 0..60 {
            let h = 1e-5;
            let mut j = DMatrix::zeros(r.len(), n);
            for k in 0..n {
                let mut xp = x.clone();
                xp[k] += h;
                let rp = self.residuals(&xp);
                for (i, (a, b)) in rp.iter().zip(&r).enumerate() {
                    j[(i, k)] = (a - b) / h;
                }
            }
            let jt = j.transpose();
            let g = &jt * DVector::from_column_slice(&r);
            let a = &jt * &j + DMatrix::identity(n, n) * lambda;
            let Some(step) = a.lu().solve(&(-g)) else {
                break;
            };
            let mut trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
            clamp(&mut trial);
            let tr = self.residuals(&trial);
            let tc: f64 = tr.iter().map(|e| e * e).sum();
            if tc < cost {
                let gain = cost - tc;
                x = trial;
                r = tr;
                cost = tc;
                lambda = (lambda * 0.3).max(1e-7);
                if gain < 1e-12 {
                    break;
                }
            } else {
                lambda *= 10.0;
                if lambda > 1e3 {
                    break;
                }
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::handshape::{find, HANDSHAPES};

    #[test]
    fn signbot_takes_the_shape_as_written() {
        let m = Model::signbot_shared();
        let f = form(find("B").unwrap(), m, "right");
        assert_eq!(f.tip_error, 0.0);
        assert_eq!(f.joints.len(), 20);
        assert!(f.missing.is_empty());
    }

    #[test]
    fn gr1t2_forms_every_shape_within_its_limits_and_couplings() {
        let m = Model::body("gr1t2").unwrap();
        for side in ["right", "left"] {
            let hand = m.hand(side).unwrap();
            for shape in &HANDSHAPES {
                let f = form(shape, &m, side);
                assert!(f.missing.is_empty(), "{}: {:?}", shape.name, f.missing);
                let q: std::collections::HashMap<usize, f64> = f.joints.iter().copied().collect();
                for &(d, v) in &f.joints {
                    let dof = &m.dofs()[d];
                    assert!(
                        v >= dof.lower - 1e-9 && v <= dof.upper + 1e-9,
                        "{}",
                        dof.name
                    );
                }
                for &(fo, le, ratio) in &hand.couplings {
                    let want = m.dofs()[fo].clamp(ratio * q[&le]);
                    assert!((q[&fo] - want).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn a_fist_and_an_open_hand_differ_on_a_robot_and_o_closes_the_circle() {
        let m = Model::body("gr1t2").unwrap();
        let hand = m.hand("right").unwrap();
        let tips_of = |name: &str| {
            let mut q = m.zero_pose();
            for (d, v) in form(find(name).unwrap(), &m, "right").joints {
                q[d] = v;
            }
            tips(&m, hand, &q)
        };
        let (five, s, o) = (tips_of("5"), tips_of("S"), tips_of("O"));
        // Closing the fist brings the index tip at least 6 cm nearer the wrist.
        let (open, closed) = (five[1].unwrap().norm(), s[1].unwrap().norm());
        assert!(open - closed > 0.06, "5 {open:.3} m, S {closed:.3} m");
        // O: thumb tip near the index tip; 5: far apart.
        let gap = |t: &[Option<Vector3<f64>>]| (t[0].unwrap() - t[1].unwrap()).norm();
        assert!(gap(&o) < 0.035, "O gap {:.3} m", gap(&o));
        assert!(gap(&five) > 0.08, "5 gap {:.3} m", gap(&five));
    }

    #[test]
    fn g1_says_which_shapes_need_fingers_it_lacks() {
        let m = Model::body("g1").unwrap();
        let missing = |name: &str| form(find(name).unwrap(), &m, "right").missing;
        assert!(missing("S").is_empty(), "S closes ring and little");
        assert_eq!(missing("5"), vec!["ring", "little"]);
        assert!(missing("1").is_empty());
    }
}
