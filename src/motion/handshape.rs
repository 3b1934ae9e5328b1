//! ASL handshapes as joint targets of one hand.
//!
//! Each shape gives, per finger, the knuckle spread and the three flexions, and for the thumb
//! its opposition and three flexions (`prox` bends the thumb's base across the palm, `inter`
//! and `dist` its two joints). Values are radians on signbot's hand (positive flexion curls
//! toward the palm; positive spread moves the index and middle toward the thumb and the ring and
//! little away from the middle). They were set by forward kinematics so that the shapes ASL
//! tells apart differ where it matters: 5 is spread and B together; S closes the thumb over the
//! fingers while A keeps it at the side; O and flat-O bring the thumb tip to the fingertips.
//! Thumb values came from placing the thumb tip where each shape puts it (a grid search over
//! the four thumb joints, refined by [`crate::model::ik`]).

use crate::model::Model;

/// One finger: knuckle spread, then flexion at the three joints (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finger {
    /// Spread at the knuckle (thumb: opposition).
    pub spread: f64,
    /// Base joint flexion (thumb: across the palm).
    pub prox: f64,
    /// Middle joint.
    pub inter: f64,
    /// Tip joint.
    pub dist: f64,
}

const fn f(spread: f64, prox: f64, inter: f64, dist: f64) -> Finger {
    Finger {
        spread,
        prox,
        inter,
        dist,
    }
}

/// A handshape: thumb, index, middle, ring, little.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Handshape {
    /// Name as written in sign files.
    pub name: &'static str,
    /// What it looks like.
    pub description: &'static str,
    /// Thumb, index, middle, ring, little.
    pub fingers: [Finger; 5],
}

const FIST: Finger = f(0.0, 1.55, 1.65, 0.9);
const FIST_INDEX: Finger = f(0.05, 1.55, 1.65, 0.9);
const STRAIGHT: Finger = f(0.0, 0.0, 0.0, 0.0);
/// Thumb swung in front of the palm and curled across the closed fingers (S, 1, V).
const THUMB_ACROSS: Finger = f(2.2, -0.5, 0.75, 1.5);
/// Thumb extended away from the index (5, L, Y).
const THUMB_OUT: Finger = f(0.2, -0.4, 0.0, 0.0);
/// Thumb folded onto the palm (B, bent-B).
const THUMB_FOLDED: Finger = f(-0.2, 0.77, 1.3, 1.5);

/// The library, in the order of the ASL handshape chart.
pub const HANDSHAPES: [Handshape; 13] = [
    Handshape {
        name: "1",
        description: "index extended, other fingers closed, thumb over the middle finger",
        fingers: [THUMB_ACROSS, STRAIGHT, FIST, FIST, FIST],
    },
    Handshape {
        name: "5",
        description: "all fingers extended and spread, thumb out",
        fingers: [
            THUMB_OUT,
            f(0.3, 0.0, 0.0, 0.0),
            f(0.08, 0.0, 0.0, 0.0),
            f(0.15, 0.0, 0.0, 0.0),
            f(0.35, 0.0, 0.0, 0.0),
        ],
    },
    Handshape {
        name: "A",
        description: "fist, thumb straight against the side of the index",
        fingers: [f(0.51, -0.38, 1.2, 1.37), FIST_INDEX, FIST, FIST, FIST],
    },
    Handshape {
        name: "B",
        description: "flat hand, fingers straight and together, thumb folded across the palm",
        fingers: [THUMB_FOLDED, STRAIGHT, STRAIGHT, STRAIGHT, STRAIGHT],
    },
    Handshape {
        name: "C",
        description: "fingers together and curved, thumb curved opposite: a C",
        fingers: [
            f(1.22, -0.5, 1.06, 1.08),
            f(0.0, 0.5, 0.7, 0.45),
            f(0.0, 0.5, 0.7, 0.45),
            f(0.0, 0.5, 0.7, 0.45),
            f(0.0, 0.5, 0.7, 0.45),
        ],
    },
    Handshape {
        name: "L",
        description: "index up, thumb out at a right angle, others closed",
        fingers: [THUMB_OUT, STRAIGHT, FIST, FIST, FIST],
    },
    Handshape {
        name: "O",
        description: "all fingertips curved to meet the thumb tip: an O",
        fingers: [
            f(1.58, -0.09, 0.12, 1.04),
            f(0.0, 0.85, 0.95, 0.6),
            f(0.0, 0.85, 0.95, 0.6),
            f(0.0, 0.85, 0.95, 0.6),
            f(0.0, 0.85, 0.95, 0.6),
        ],
    },
    Handshape {
        name: "flat-O",
        description: "fingers straight but bent at the knuckles, tips on the thumb tip",
        fingers: [
            f(1.58, 0.28, 0.0, 0.0),
            f(0.0, 1.0, 0.3, 0.15),
            f(0.0, 1.0, 0.3, 0.15),
            f(0.0, 1.0, 0.3, 0.15),
            f(0.0, 1.0, 0.3, 0.15),
        ],
    },
    Handshape {
        name: "S",
        description: "fist, thumb closed over the front of the fingers",
        fingers: [THUMB_ACROSS, FIST, FIST, FIST, FIST],
    },
    Handshape {
        name: "V",
        description: "index and middle extended and spread, others closed under the thumb",
        fingers: [
            THUMB_ACROSS,
            f(0.3, 0.0, 0.0, 0.0),
            f(-0.2, 0.0, 0.0, 0.0),
            FIST,
            FIST,
        ],
    },
    Handshape {
        name: "Y",
        description: "thumb and little finger out, others closed",
        fingers: [THUMB_OUT, FIST, FIST, FIST, f(0.4, 0.0, 0.0, 0.0)],
    },
    Handshape {
        name: "bent-B",
        description: "flat fingers together, bent 90° at the knuckles",
        fingers: [
            THUMB_FOLDED,
            f(0.0, 1.5, 0.0, 0.0),
            f(0.0, 1.5, 0.0, 0.0),
            f(0.0, 1.5, 0.0, 0.0),
            f(0.0, 1.5, 0.0, 0.0),
        ],
    },
    Handshape {
        name: "claw-5",
        description: "spread like 5, every finger curved like a claw",
        fingers: [
            f(0.48, -0.5, 0.47, 1.5),
            f(0.3, 0.35, 1.0, 0.8),
            f(0.08, 0.35, 1.0, 0.8),
            f(0.15, 0.35, 1.0, 0.8),
            f(0.35, 0.35, 1.0, 0.8),
        ],
    },
];

/// Names of the fingers as in joint names, thumb first.
pub const FINGER_NAMES: [&str; 5] = ["thumb", "index", "middle", "ring", "little"];

/// Looks a handshape up by name (case-insensitive, `flat_o`/`flat-o`/`flatO` alike).
pub fn find(name: &str) -> Option<&'static Handshape> {
    let norm = |s: &str| s.to_lowercase().replace(['-', '_', ' '], "");
    HANDSHAPES.iter().find(|h| norm(h.name) == norm(name))
}

/// The names of every handshape, for error messages.
pub fn names() -> Vec<&'static str> {
    HANDSHAPES.iter().map(|h| h.name).collect()
}

impl Handshape {
    /// The joint targets of this shape for `side` ("right" or "left") on `model`: (DoF
    /// index, value). See [`super::handform`] for hands other than signbot's.
    pub fn joints(&self, model: &Model, side: &str) -> Vec<(usize, f64)> {
        super::handform::form(self, model, side).joints
    }

    /// Writes this shape into the hand of `side` in `q`.
    pub fn apply(&self, model: &Model, side: &str, q: &mut [f64]) {
        for (d, v) in self.joints(model, side) {
            q[d] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn tips(m: &Model, shape: &Handshape) -> Vec<Vector3<f64>> {
        let mut q = m.zero_pose();
        shape.apply(m, "right", &mut q);
        let poses = m.link_poses(&q);
        FINGER_NAMES
            .iter()
            .map(|f| {
                poses[m.link(&format!("right_{f}_tip")).unwrap()]
                    .translation
                    .vector
            })
            .collect()
    }

    /// Tip positions in the hand's frame: x toward the thumb, y out of the palm, z along the fingers.
    fn hand_tips(m: &Model, name: &str) -> Vec<Vector3<f64>> {
        let shape = find(name).unwrap();
        let mut q = m.zero_pose();
        shape.apply(m, "right", &mut q);
        let poses = m.link_poses(&q);
        let hand = poses[m.link("right_hand_link").unwrap()];
        tips(m, shape)
            .iter()
            .map(|t| {
                let local = hand
                    .inverse_transform_point(&nalgebra::Point3::from(*t))
                    .coords;
                Vector3::new(local.x, local.y, -local.z)
            })
            .collect()
    }

    #[test]
    fn every_shape_is_within_the_joint_limits_and_complete() {
        let m = std::sync::Arc::new(Model::signbot());
        for h in &HANDSHAPES {
            for (d, v) in h.joints(&m, "left") {
                let dof = &m.dofs()[d];
                assert!(v >= dof.lower && v <= dof.upper, "{}: {}", h.name, dof.name);
            }
            assert_eq!(h.joints(&m, "right").len(), 20, "{}", h.name);
            assert_eq!(find(&h.name.to_uppercase()).unwrap().name, h.name);
        }
        assert_eq!(find("flat_o").unwrap().name, "flat-O");
        assert!(find("Q").is_none());
    }

    #[test]
    fn five_is_spread_and_b_is_together() {
        let m = std::sync::Arc::new(Model::signbot());
        let spread = |n: &str| {
            let t = hand_tips(&m, n);
            (t[1] - t[4]).norm()
        };
        assert!(
            spread("5") > spread("B") + 0.03,
            "5 {} vs B {}",
            spread("5"),
            spread("B")
        );
    }

    #[test]
    fn s_closes_the_thumb_over_the_fingers_and_a_keeps_it_at_the_side() {
        let m = std::sync::Arc::new(Model::signbot());
        let s = hand_tips(&m, "S");
        let a = hand_tips(&m, "A");
        // S: the thumb tip lies in front of the palm (y > 0), between index and ring (x).
        assert!(s[0].y > 0.02, "S thumb in front: {:?}", s[0]);
        assert!(
            s[0].x < 0.02 && s[0].x > -0.02,
            "S thumb across the fingers: {:?}",
            s[0]
        );
        // A: the thumb tip stays on the thumb side, beyond the index knuckle.
        assert!(a[0].x > 0.025, "A thumb at the side: {:?}", a[0]);
    }

    #[test]
    fn o_shapes_close_the_circle() {
        let m = std::sync::Arc::new(Model::signbot());
        for name in ["O", "flat-O"] {
            let t = hand_tips(&m, name);
            let gap = (t[0] - t[1]).norm();
            assert!(gap < 0.02, "{name}: thumb tip {gap} m from the index tip");
        }
        let c = hand_tips(&m, "C");
        let gap = (c[0] - c[1]).norm();
        assert!(gap > 0.04, "C stays open: {gap}");
    }

    #[test]
    fn every_pair_of_shapes_looks_different() {
        let m = std::sync::Arc::new(Model::signbot());
        let all: Vec<(&str, Vec<Vector3<f64>>)> = HANDSHAPES
            .iter()
            .map(|h| (h.name, hand_tips(&m, h.name)))
            .collect();
        for (i, (a, ta)) in all.iter().enumerate() {
            for (b, tb) in &all[i + 1..] {
                let most = ta
                    .iter()
                    .zip(tb)
                    .map(|(x, y)| (x - y).norm())
                    .fold(0.0, f64::max);
                assert!(
                    most > 0.015,
                    "{a} and {b}: no fingertip differs by more than {most} m"
                );
            }
        }
    }
}
