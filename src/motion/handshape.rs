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
    /// Name as written in sign files (ASL-LEX's class name for the shapes added with it).
    pub name: &'static str,
    /// Other names of the same shape (ASL-LEX's, where the library's name came first).
    pub aliases: &'static [&'static str],
    /// What it looks like.
    pub description: &'static str,
    /// Thumb, index, middle, ring, little.
    pub fingers: [Finger; 5],
}

// Finger states, named as ASL-LEX codes a selected finger's flexion: fully open (straight),
// flat (bent at the base knuckle only), bent (hooked: the two outer joints flexed, the base
// straight), curved (every joint a little, as in C), fully closed (a fist).
const FIST: Finger = f(0.0, 1.55, 1.65, 0.9);
const FIST_INDEX: Finger = f(0.05, 1.55, 1.65, 0.9);
const STRAIGHT: Finger = f(0.0, 0.0, 0.0, 0.0);
const fn open(spread: f64) -> Finger {
    f(spread, 0.0, 0.0, 0.0)
}
const fn flat(spread: f64) -> Finger {
    f(spread, 1.1, 0.1, 0.05)
}
const fn bent(spread: f64) -> Finger {
    f(spread, 0.15, 1.45, 1.1)
}
const fn curved(spread: f64) -> Finger {
    f(spread, 0.5, 0.7, 0.45)
}
/// Each finger's knuckle spread in a spread hand (5): index, middle, ring, little.
const SPREAD: [f64; 4] = [0.3, 0.08, 0.15, 0.35];
/// As far apart as the knuckles go: hooked fingers show their spread only this wide.
const WIDE: [f64; 4] = [0.4, 0.1, 0.3, 0.4];
/// Index and middle apart (V).
const V_SPREAD: [f64; 2] = [0.3, -0.2];

/// Thumb swung in front of the palm and curled across the closed fingers (S, 1, V).
const THUMB_ACROSS: Finger = f(2.2, -0.5, 0.75, 1.5);
/// Thumb extended away from the index (5, L, Y).
const THUMB_OUT: Finger = f(0.2, -0.4, 0.0, 0.0);
/// Thumb folded onto the palm (B, bent-B).
const THUMB_FOLDED: Finger = f(-0.2, 0.77, 1.3, 1.5);
/// Thumb straight along the side of the index, not across the palm (open B, flat B).
const THUMB_ALONG: Finger = f(0.0, -0.1, 0.1, 0.05);
/// Thumb straight against the side of the closed index (A).
const THUMB_SIDE: Finger = f(0.51, -0.38, 1.2, 1.37);

// Thumbs that touch: each puts the thumb tip on the point of its shape named in the test
// `contact_thumbs_touch_their_fingers` (solved by [`crate::model::ik`] on the thumb's four
// joints from four starts, then rounded).
const THUMB_E: Finger = f(1.68, 0.18, 0.20, 0.65);
const THUMB_UNDER: Finger = f(2.04, 0.08, 0.18, 0.67);
const THUMB_UNDER_INDEX: Finger = f(1.67, -0.16, 0.50, 1.11);
const THUMB_TO_HOOKED_INDEX: Finger = f(1.35, 0.06, 0.64, 0.67);
const THUMB_TO_CURVED_INDEX: Finger = f(1.47, -0.08, 0.42, 0.52);
const THUMB_TO_MIDDLE_BASE: Finger = f(2.15, 0.27, 0.13, 0.88);
const THUMB_TO_MIDDLE: Finger = f(1.76, -0.41, 0.20, 1.05);
const THUMB_TO_MIDDLE_CURVED: Finger = f(1.79, -0.05, 0.14, 0.66);
const THUMB_TO_RING: Finger = f(2.09, -0.22, 0.39, 0.53);
const THUMB_TO_LITTLE: Finger = f(-0.20, 1.14, 1.25, 1.01);

/// The library: the ASL handshape chart's shapes first, then every other class ASL-LEX 2.0
/// codes (its names), so that every entry it holds can be formed.
pub const HANDSHAPES: [Handshape; 58] = [
    Handshape {
        name: "1",
        aliases: &[],
        description: "index extended, other fingers closed, thumb over the middle finger",
        fingers: [THUMB_ACROSS, STRAIGHT, FIST, FIST, FIST],
    },
    Handshape {
        name: "5",
        aliases: &[],
        description: "all fingers extended and spread, thumb out",
        fingers: [
            THUMB_OUT,
            open(SPREAD[0]),
            open(SPREAD[1]),
            open(SPREAD[2]),
            open(SPREAD[3]),
        ],
    },
    Handshape {
        name: "A",
        aliases: &[],
        description: "fist, thumb straight against the side of the index",
        fingers: [THUMB_SIDE, FIST_INDEX, FIST, FIST, FIST],
    },
    Handshape {
        name: "B",
        aliases: &["closed_b"],
        description: "flat hand, fingers straight and together, thumb folded across the palm",
        fingers: [THUMB_FOLDED, STRAIGHT, STRAIGHT, STRAIGHT, STRAIGHT],
    },
    Handshape {
        name: "C",
        aliases: &[],
        description: "fingers together and curved, thumb curved opposite: a C",
        fingers: [
            f(1.22, -0.5, 1.06, 1.08),
            curved(0.0),
            curved(0.0),
            curved(0.0),
            curved(0.0),
        ],
    },
    Handshape {
        name: "L",
        aliases: &[],
        description: "index up, thumb out at a right angle, others closed",
        fingers: [THUMB_OUT, STRAIGHT, FIST, FIST, FIST],
    },
    Handshape {
        name: "O",
        aliases: &[],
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
        aliases: &[],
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
        aliases: &[],
        description: "fist, thumb closed over the front of the fingers",
        fingers: [THUMB_ACROSS, FIST, FIST, FIST, FIST],
    },
    Handshape {
        name: "V",
        aliases: &[],
        description: "index and middle extended and spread, others closed under the thumb",
        fingers: [
            THUMB_ACROSS,
            open(V_SPREAD[0]),
            open(V_SPREAD[1]),
            FIST,
            FIST,
        ],
    },
    Handshape {
        name: "Y",
        aliases: &[],
        description: "thumb and little finger out, others closed",
        fingers: [THUMB_OUT, FIST, FIST, FIST, open(0.4)],
    },
    Handshape {
        name: "bent-B",
        aliases: &[],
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
        aliases: &["curved_5"],
        description: "spread like 5, every finger curved like a claw",
        fingers: [
            f(0.48, -0.5, 0.47, 1.5),
            f(0.3, 0.35, 1.0, 0.8),
            f(0.08, 0.35, 1.0, 0.8),
            f(0.15, 0.35, 1.0, 0.8),
            f(0.35, 0.35, 1.0, 0.8),
        ],
    },
    Handshape {
        name: "lax",
        aliases: &["rest"],
        description: "relaxed: every finger a little curled (a hand at rest, ASL-LEX's `Lax`)",
        fingers: [
            f(0.4, 0.1, 0.2, 0.2),
            f(0.05, 0.25, 0.35, 0.2),
            f(0.0, 0.3, 0.4, 0.2),
            f(0.05, 0.35, 0.45, 0.2),
            f(0.1, 0.4, 0.45, 0.2),
        ],
    },
    // ASL-LEX's other classes. Each is written from its coding (selected fingers, their
    // flexion and spread, thumb open or closed, thumb contact): the non-selected fingers
    // are closed when the selected ones are open and extended otherwise, as ASL-LEX's
    // coding manual describes; the thumb values of the contact shapes put its tip on the
    // finger named, found as the library's first ones were (see the module comment).
    Handshape {
        name: "open_b",
        aliases: &[],
        description: "flat hand, fingers straight and together, thumb straight beside them",
        fingers: [THUMB_ALONG, STRAIGHT, STRAIGHT, STRAIGHT, STRAIGHT],
    },
    Handshape {
        name: "flat_b",
        aliases: &[],
        description: "fingers together and straight, bent at the knuckles; thumb beside them",
        fingers: [THUMB_ALONG, flat(0.0), flat(0.0), flat(0.0), flat(0.0)],
    },
    Handshape {
        name: "4",
        aliases: &[],
        description: "four fingers extended and spread, thumb folded on the palm",
        fingers: [
            THUMB_FOLDED,
            open(SPREAD[0]),
            open(SPREAD[1]),
            open(SPREAD[2]),
            open(SPREAD[3]),
        ],
    },
    Handshape {
        name: "flat_4",
        aliases: &[],
        description: "four fingers spread, bent at the knuckles; thumb folded on the palm",
        fingers: [
            THUMB_FOLDED,
            flat(SPREAD[0]),
            flat(SPREAD[1]),
            flat(SPREAD[2]),
            flat(SPREAD[3]),
        ],
    },
    Handshape {
        name: "curved_4",
        aliases: &[],
        description: "four fingers spread and curved, thumb folded on the palm",
        fingers: [
            THUMB_FOLDED,
            curved(SPREAD[0]),
            curved(SPREAD[1]),
            curved(SPREAD[2]),
            curved(SPREAD[3]),
        ],
    },
    Handshape {
        name: "flatspread_5",
        aliases: &[],
        description: "5 bent at the knuckles: fingers spread and straight, thumb out",
        fingers: [
            THUMB_OUT,
            flat(SPREAD[0]),
            flat(SPREAD[1]),
            flat(SPREAD[2]),
            flat(SPREAD[3]),
        ],
    },
    Handshape {
        name: "stacked_5",
        aliases: &[],
        description: "fingers straight, each bent more at its knuckle than the last, thumb out",
        fingers: [
            THUMB_OUT,
            f(0.2, 0.25, 0.0, 0.0),
            f(0.05, 0.6, 0.0, 0.0),
            f(0.1, 0.95, 0.0, 0.0),
            f(0.25, 1.3, 0.0, 0.0),
        ],
    },
    Handshape {
        name: "open_e",
        aliases: &[],
        description: "fingers together and hooked, thumb out of the way",
        fingers: [THUMB_ALONG, bent(0.0), bent(0.0), bent(0.0), bent(0.0)],
    },
    Handshape {
        name: "spread_open_e",
        aliases: &[],
        description: "fingers spread and hooked, thumb out",
        fingers: [
            THUMB_OUT,
            bent(WIDE[0]),
            bent(WIDE[1]),
            bent(WIDE[2]),
            bent(WIDE[3]),
        ],
    },
    Handshape {
        name: "e",
        aliases: &[],
        description: "fingers together and hooked over the thumb, which lies across the palm",
        fingers: [THUMB_E, bent(0.0), bent(0.0), bent(0.0), bent(0.0)],
    },
    Handshape {
        name: "spread_e",
        aliases: &["closed_e"],
        description: "fingers spread and hooked over the thumb across the palm",
        fingers: [
            THUMB_E,
            bent(WIDE[0]),
            bent(WIDE[1]),
            bent(WIDE[2]),
            bent(WIDE[3]),
        ],
    },
    Handshape {
        name: "flat_m",
        aliases: &[],
        description: "fingers together, bent at the knuckles over the thumb tucked under them",
        fingers: [THUMB_UNDER, flat(0.0), flat(0.0), flat(0.0), flat(0.0)],
    },
    Handshape {
        name: "flat_n",
        aliases: &[],
        description: "index and middle bent at the knuckles over the tucked thumb, others closed",
        fingers: [THUMB_UNDER, flat(0.0), flat(0.0), FIST, FIST],
    },
    Handshape {
        name: "n",
        aliases: &[],
        description: "index and middle curved over the tucked thumb, others closed",
        fingers: [THUMB_UNDER, curved(0.0), curved(0.0), FIST, FIST],
    },
    Handshape {
        name: "bent_1",
        aliases: &["x"],
        description: "index hooked, others closed, thumb over the middle finger",
        fingers: [THUMB_ACROSS, bent(0.05), FIST, FIST, FIST],
    },
    Handshape {
        name: "flat_1",
        aliases: &[],
        description: "index straight but bent at its knuckle, others closed under the thumb",
        fingers: [THUMB_ACROSS, flat(0.05), FIST, FIST, FIST],
    },
    Handshape {
        name: "curved_1",
        aliases: &[],
        description: "index curved, others closed under the thumb",
        fingers: [THUMB_ACROSS, curved(0.05), FIST, FIST, FIST],
    },
    Handshape {
        name: "bent_l",
        aliases: &[],
        description: "L with the index hooked",
        fingers: [THUMB_OUT, bent(0.05), FIST, FIST, FIST],
    },
    Handshape {
        name: "curved_l",
        aliases: &[],
        description: "L with index and thumb curved toward each other, not touching",
        fingers: [f(1.0, -0.4, 0.6, 0.5), curved(0.05), FIST, FIST, FIST],
    },
    Handshape {
        name: "g",
        aliases: &[],
        description: "index straight, bent at its knuckle, thumb straight below it; others closed",
        fingers: [THUMB_ALONG, flat(0.05), FIST, FIST, FIST],
    },
    Handshape {
        name: "baby_o",
        aliases: &[],
        description: "index tip hooked onto the thumb tip, others closed",
        fingers: [THUMB_TO_HOOKED_INDEX, bent(0.05), FIST, FIST, FIST],
    },
    Handshape {
        name: "f",
        aliases: &[],
        description: "index curved to meet the thumb tip, the other three extended and spread",
        fingers: [
            THUMB_TO_CURVED_INDEX,
            f(0.05, 0.75, 0.9, 0.6),
            open(SPREAD[1]),
            open(SPREAD[2]),
            open(SPREAD[3]),
        ],
    },
    Handshape {
        name: "open_f",
        aliases: &[],
        description: "F opened: index curved toward the thumb without touching, others spread",
        fingers: [
            f(1.0, -0.4, 0.6, 0.5),
            curved(0.05),
            open(SPREAD[1]),
            open(SPREAD[2]),
            open(SPREAD[3]),
        ],
    },
    Handshape {
        name: "t",
        aliases: &[],
        description: "fist with the thumb tip between index and middle, index curled over it",
        fingers: [THUMB_UNDER_INDEX, f(0.05, 1.2, 1.3, 0.7), FIST, FIST, FIST],
    },
    Handshape {
        name: "h",
        aliases: &["u"],
        description: "index and middle extended together, others closed under the thumb",
        fingers: [THUMB_ACROSS, STRAIGHT, STRAIGHT, FIST, FIST],
    },
    Handshape {
        name: "open_h",
        aliases: &[],
        description: "index and middle extended together, thumb out",
        fingers: [THUMB_OUT, STRAIGHT, STRAIGHT, FIST, FIST],
    },
    Handshape {
        name: "flat_h",
        aliases: &[],
        description: "index and middle together, bent at the knuckles; others closed",
        fingers: [THUMB_ACROSS, flat(0.0), flat(0.0), FIST, FIST],
    },
    Handshape {
        name: "curved_h",
        aliases: &[],
        description: "index and middle together and curved; others closed",
        fingers: [THUMB_ACROSS, curved(0.0), curved(0.0), FIST, FIST],
    },
    Handshape {
        name: "curved_v",
        aliases: &[],
        description: "V with both fingers curved",
        fingers: [
            THUMB_ACROSS,
            curved(V_SPREAD[0]),
            curved(V_SPREAD[1]),
            FIST,
            FIST,
        ],
    },
    Handshape {
        name: "bent_v",
        aliases: &[],
        description: "V with both fingers hooked",
        fingers: [
            THUMB_ACROSS,
            bent(V_SPREAD[0]),
            bent(V_SPREAD[1]),
            FIST,
            FIST,
        ],
    },
    Handshape {
        name: "flat_v",
        aliases: &[],
        description: "V bent at the knuckles, fingers straight",
        fingers: [THUMB_ACROSS, flat(WIDE[0]), flat(-0.2), FIST, FIST],
    },
    Handshape {
        name: "3",
        aliases: &[],
        description: "V with the thumb out",
        fingers: [THUMB_OUT, open(V_SPREAD[0]), open(V_SPREAD[1]), FIST, FIST],
    },
    Handshape {
        name: "r",
        aliases: &[],
        description: "index and middle extended and crossed, others closed under the thumb",
        fingers: [
            THUMB_ACROSS,
            f(-0.45, 0.1, 0.0, 0.0),
            f(0.4, -0.1, 0.0, 0.0),
            FIST,
            FIST,
        ],
    },
    Handshape {
        name: "p",
        aliases: &["k"],
        description: "index extended, middle straight out at its knuckle, thumb tip on the middle",
        fingers: [
            THUMB_TO_MIDDLE_BASE,
            STRAIGHT,
            f(-0.15, 1.0, 0.0, 0.0),
            FIST,
            FIST,
        ],
    },
    Handshape {
        name: "8",
        aliases: &[],
        description: "middle finger bent at the knuckle onto the thumb tip, others spread",
        fingers: [
            THUMB_TO_MIDDLE,
            open(SPREAD[0]),
            f(0.0, 1.35, 0.6, 0.35),
            open(SPREAD[2]),
            open(SPREAD[3]),
        ],
    },
    Handshape {
        name: "open_8",
        aliases: &[],
        description: "middle finger bent forward at the knuckle, others spread, thumb out",
        fingers: [
            THUMB_OUT,
            open(SPREAD[0]),
            f(0.0, 1.1, 0.1, 0.05),
            open(SPREAD[2]),
            open(SPREAD[3]),
        ],
    },
    Handshape {
        name: "d",
        aliases: &[],
        description: "index extended, the other three curved onto the thumb tip",
        fingers: [
            THUMB_TO_MIDDLE_CURVED,
            STRAIGHT,
            f(0.0, 0.85, 0.95, 0.6),
            f(0.0, 0.85, 0.95, 0.6),
            f(0.0, 0.85, 0.95, 0.6),
        ],
    },
    Handshape {
        name: "7",
        aliases: &[],
        description: "ring finger curved onto the thumb tip, the others extended",
        fingers: [
            THUMB_TO_RING,
            open(SPREAD[0]),
            open(SPREAD[1]),
            f(0.0, 0.85, 0.95, 0.6),
            open(SPREAD[3]),
        ],
    },
    Handshape {
        name: "w",
        aliases: &[],
        description: "index, middle and ring extended and spread, little finger on the thumb tip",
        fingers: [
            THUMB_TO_LITTLE,
            open(SPREAD[0]),
            open(SPREAD[1]),
            open(SPREAD[2]),
            f(-0.2, 1.5, 1.5, 0.9),
        ],
    },
    Handshape {
        name: "i",
        aliases: &[],
        description: "little finger extended, others closed under the thumb",
        fingers: [THUMB_ACROSS, FIST, FIST, FIST, open(0.2)],
    },
    Handshape {
        name: "ily",
        aliases: &[],
        description: "thumb, index and little finger extended (I LOVE YOU)",
        fingers: [THUMB_OUT, STRAIGHT, FIST, FIST, open(0.4)],
    },
    Handshape {
        name: "horns",
        aliases: &[],
        description: "index and little finger extended, others closed under the thumb",
        fingers: [THUMB_ACROSS, STRAIGHT, FIST, FIST, open(0.3)],
    },
    Handshape {
        name: "flat_horns",
        aliases: &["flat_ily"],
        description: "index and little finger straight, bent at the knuckles; others closed",
        fingers: [THUMB_ACROSS, flat(0.05), FIST, FIST, flat(0.3)],
    },
    Handshape {
        name: "goody_goody",
        aliases: &[],
        description: "index, middle and little finger extended together, ring closed, thumb out",
        fingers: [THUMB_ALONG, STRAIGHT, STRAIGHT, FIST, STRAIGHT],
    },
];

/// Names of the fingers as in joint names, thumb first.
pub const FINGER_NAMES: [&str; 5] = ["thumb", "index", "middle", "ring", "little"];

/// Looks a handshape up by name or alias (case-insensitive, `flat_o`/`flat-o`/`flatO`
/// alike).
pub fn find(name: &str) -> Option<&'static Handshape> {
    let norm = |s: &str| s.to_lowercase().replace(['-', '_', ' '], "");
    let want = norm(name);
    HANDSHAPES
        .iter()
        .find(|h| norm(h.name) == want || h.aliases.iter().any(|a| norm(a) == want))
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
        // Fingertips and the fingers' middle joints. Spread turns a finger about the palm's
        // normal, so a finger curled toward the palm moves little with it: V and H curved
        // or bent at the knuckles differ by 1.3 cm (flat V spread as wide as it goes), hence 1.2 cm
        // here.
        let points = |name: &str| {
            let mut q = m.zero_pose();
            find(name).unwrap().apply(&m, "right", &mut q);
            let poses = m.link_poses(&q);
            let mut p = hand_tips(&m, name);
            for f in &FINGER_NAMES[1..] {
                let l = m.link(&format!("right_{f}_intermediate_link")).unwrap();
                p.push(poses[l].translation.vector);
            }
            p
        };
        let all: Vec<(&str, Vec<Vector3<f64>>)> = HANDSHAPES
            .iter()
            .map(|h| (h.name, points(h.name)))
            .collect();
        let mut alike = Vec::new();
        for (i, (a, ta)) in all.iter().enumerate() {
            for (b, tb) in &all[i + 1..] {
                let most = ta
                    .iter()
                    .zip(tb)
                    .map(|(x, y)| (x - y).norm())
                    .fold(0.0, f64::max);
                if most <= 0.012 {
                    alike.push(format!("{a} and {b} ({:.1} cm)", most * 100.0));
                }
            }
        }
        assert!(
            alike.is_empty(),
            "no fingertip nor middle joint differs by more than 1.2 cm: {alike:?}"
        );
    }

    /// The thumbs that touch: (constant, shape, the points its tip goes to (their mean),
    /// then this far toward the palm (m)).
    const CONTACTS: [(&str, &str, &[&str], f64); 10] = [
        (
            "THUMB_E",
            "e",
            &["right_index_tip", "right_middle_tip"],
            0.012,
        ),
        (
            "THUMB_UNDER",
            "flat_m",
            &[
                "right_middle_intermediate_link",
                "right_ring_intermediate_link",
            ],
            0.018,
        ),
        (
            "THUMB_UNDER_INDEX",
            "t",
            &[
                "right_index_intermediate_link",
                "right_middle_intermediate_link",
            ],
            0.012,
        ),
        ("THUMB_TO_HOOKED_INDEX", "baby_o", &["right_index_tip"], 0.0),
        ("THUMB_TO_CURVED_INDEX", "f", &["right_index_tip"], 0.0),
        (
            "THUMB_TO_MIDDLE_BASE",
            "p",
            &["right_middle_intermediate_link"],
            0.0,
        ),
        ("THUMB_TO_MIDDLE", "8", &["right_middle_tip"], 0.0),
        ("THUMB_TO_MIDDLE_CURVED", "d", &["right_middle_tip"], 0.0),
        ("THUMB_TO_RING", "7", &["right_ring_tip"], 0.0),
        ("THUMB_TO_LITTLE", "w", &["right_little_tip"], 0.0),
    ];

    /// Where each contact thumb's tip must go, with the shape's fingers posed.
    fn contact_targets(m: &Model) -> Vec<(&'static str, Vec<f64>, Vector3<f64>)> {
        CONTACTS
            .iter()
            .map(|&(name, shape, links, inward)| {
                let mut q = m.zero_pose();
                find(shape).unwrap().apply(m, "right", &mut q);
                let poses = m.link_poses(&q);
                let mut target = Vector3::zeros();
                for l in links {
                    target += poses[m.link(l).unwrap()].translation.vector;
                }
                target /= links.len() as f64;
                let hand = poses[m.link("right_hand_link").unwrap()];
                (name, q, target + hand.rotation * (Vector3::y() * inward))
            })
            .collect()
    }

    #[test]
    fn contact_thumbs_touch_their_fingers() {
        let m = Model::signbot();
        let tip = m.link("right_thumb_tip").unwrap();
        for (name, q, target) in contact_targets(&m) {
            let gap = (m.link_poses(&q)[tip].translation.vector - target).norm();
            // Rounding the solved angles to 0.01 rad moves the tip up to ~2 mm; W's little
            // finger is 2 mm beyond the thumb's reach.
            assert!(gap < 0.005, "{name}: thumb tip {gap:.4} m from its target");
        }
    }

    /// Not a check: solves the contact thumbs' angles again after a shape's fingers change
    /// (`cargo test --lib solve_contact_thumbs -- --ignored --nocapture` prints them).
    #[test]
    #[ignore]
    fn solve_contact_thumbs() {
        use crate::model::ik::{self, IkGoal, IkOptions};
        let m = Model::signbot();
        let thumb: Vec<usize> = ["opposition", "prox", "inter", "dist"]
            .iter()
            .map(|p| m.dof(&format!("right_thumb_{p}_joint")).unwrap())
            .collect();
        let goal = |position| IkGoal {
            site: m.link("right_thumb_tip").unwrap(),
            offset: Vector3::zeros(),
            position,
            orientation: None,
        };
        for (name, q, target) in contact_targets(&m) {
            let mut best = (f64::INFINITY, vec![]);
            for start in [
                [1.58, -0.09, 0.12, 1.04],
                [2.2, -0.5, 0.75, 1.5],
                [1.2, 0.3, 0.5, 0.5],
                [0.8, 0.6, 0.8, 0.8],
            ] {
                let mut qq = q.clone();
                for (d, v) in thumb.iter().zip(start) {
                    qq[*d] = v;
                }
                let r = ik::solve(&m, &mut qq, &thumb, &goal(target), &IkOptions::default());
                if r.position_error < best.0 {
                    best = (r.position_error, thumb.iter().map(|d| qq[*d]).collect());
                }
            }
            let v = &best.1;
            println!(
                "const {name}: Finger = f({:.2}, {:.2}, {:.2}, {:.2}); // {:.1} mm",
                v[0],
                v[1],
                v[2],
                v[3],
                best.0 * 1000.0
            );
        }
    }
}
