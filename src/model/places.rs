//! Places a sign puts a hand point at: the body's named locations, and points on the other
//! arm and hand (its palm, fingers, wrist, forearm), as ASL-LEX codes them.
//!
//! Body locations come from the body description. A name the description gives per side
//! (`right_eye`, `left_eye`) may be asked for without the side (`eye`): the hand's own side
//! is meant, as a signer's dominant hand touches its own cheek. Points on the other arm are
//! worked out from that arm's pose, since they move with it: from the hand's sites (palm,
//! wrist, fingertips), its frame (palm normal, thumb and finger directions) and the arm's
//! joints (elbow, shoulder). Surface offsets scale with the hand's length, palm to middle
//! fingertip (12 cm on signbot's hand). A place may also be a point between two others
//! (`chin..neutral@0.25`).

use super::{Hand, Model};
use nalgebra::{Isometry3, Vector3};

/// The places on the other arm and hand, each written `other_<place>`.
pub const ARM_PLACES: [&str; 17] = [
    "palm",
    "palm_back",
    "heel",
    "finger_tip",
    "finger_front",
    "finger_back",
    "finger_radial",
    "finger_ulnar",
    "wrist_back",
    "wrist_front",
    "forearm_back",
    "forearm_front",
    "forearm_ulnar",
    "forearm_radial",
    "elbow_back",
    "elbow_front",
    "upper_arm",
];

/// Where on the body a place is: it sets how a hand is turned there and what "away" from it
/// means (ASL-LEX's major locations, with the other hand and arm as one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// The head, face and neck.
    Head,
    /// The torso, hips and shoulders.
    Torso,
    /// Neutral space in front of the body.
    Neutral,
    /// On the other hand or arm (`other_…`).
    OtherArm,
}

/// The region of place `name` (a body location without its side, or `other_…`).
pub fn region(name: &str) -> Region {
    match name {
        n if n.starts_with("other_") => Region::OtherArm,
        "neutral" => Region::Neutral,
        "chest" | "torso_mid" | "torso_bottom" | "waist" | "hip" | "clavicle" | "shoulder"
        | "shoulder_top" => Region::Torso,
        _ => Region::Head,
    }
}

/// Whether place `name` lies on the midline, one place for both hands, rather than one per
/// side (an eye, a cheek, a hip).
pub fn on_midline(name: &str) -> bool {
    matches!(
        name,
        "neutral"
            | "chest"
            | "torso_mid"
            | "torso_bottom"
            | "waist"
            | "neck"
            | "head_top"
            | "forehead"
            | "nose"
            | "mouth"
            | "upper_lip"
            | "chin"
            | "under_chin"
    )
}

/// The hand length the surface offsets below are written for (m): signbot's palm site to
/// its middle fingertip.
const HAND_LENGTH: f64 = 0.12;

/// The other side's name.
pub fn other_side(side: &str) -> &'static str {
    if side == "right" {
        "left"
    } else {
        "right"
    }
}

/// The world position of `name` for the hand of `side`, with the links at `poses`; or what
/// is wrong, with the places this body has.
pub fn place(
    model: &Model,
    name: &str,
    side: &str,
    poses: &[Isometry3<f64>],
) -> Result<Vector3<f64>, String> {
    // `A..B@F`: the point a fraction F of the way from place A to place B (`A..B`: halfway),
    // for paths between two places that a sign file cannot measure.
    if let Some((a, rest)) = name.split_once("..") {
        let (b, f) = match rest.split_once('@') {
            Some((b, f)) => (
                b,
                f.parse::<f64>()
                    .ok()
                    .filter(|f| (0.0..=1.0).contains(f))
                    .ok_or_else(|| format!("`{name}`: after `@` give a fraction from 0 to 1"))?,
            ),
            None => (rest, 0.5),
        };
        let (pa, pb) = (place(model, a, side, poses)?, place(model, b, side, poses)?);
        return Ok(pa + (pb - pa) * f);
    }
    if let Some(arm_place) = name.strip_prefix("other_") {
        let other = other_side(side);
        let hand = model
            .hand(other)
            .ok_or_else(|| format!("this body has no {other} hand for `{name}`"))?;
        return on_arm(model, hand, other, arm_place, poses).ok_or_else(|| {
            format!(
                "unknown place `{name}` on the other arm; use other_{}",
                ARM_PLACES.join(", other_")
            )
        });
    }
    let sided = format!("{side}_{name}");
    let site = model
        .location(name)
        .or_else(|| model.location(&sided))
        .ok_or_else(|| {
            format!(
                "unknown location `{name}`; this body has {}, other_<place> on the other arm \
                 ({}) or rest",
                names(model).join(", "),
                ARM_PLACES.join(", ")
            )
        })?;
    Ok(model.site_position(site, poses))
}

/// The body's location names, a per-side pair (`right_eye`, `left_eye`) once without its
/// side (`eye`).
pub fn names(model: &Model) -> Vec<String> {
    let mut out: Vec<String> = model
        .location_names()
        .iter()
        .map(|n| {
            n.strip_prefix("right_")
                .or_else(|| n.strip_prefix("left_"))
                .unwrap_or(n)
                .to_owned()
        })
        .collect();
    out.sort();
    out.dedup();
    out
}

/// A point on the arm and hand of `side` (see [`ARM_PLACES`]), or `None` for an unknown name
/// or a hand without the sites it needs.
fn on_arm(
    model: &Model,
    hand: &Hand,
    side: &str,
    name: &str,
    poses: &[Isometry3<f64>],
) -> Option<Vector3<f64>> {
    let site = |s: &str| Some(model.site_position(hand.sites.get(s)?, poses));
    let palm = site("palm")?;
    let wrist = site("wrist")?;
    let index = site("index_tip")?;
    let middle = site("middle_tip").unwrap_or(index);
    // The fingertip farthest from the thumb that the hand has.
    let outer = site("little_tip")
        .or_else(|| site("ring_tip"))
        .unwrap_or(middle);
    let r = poses[hand.sites.get("wrist")?.link].rotation * hand.frame;
    let y = r * Vector3::y();
    let normal = if side == "right" { y } else { -y };
    let thumb = r * Vector3::x();
    let along = -(r * Vector3::z());
    let s = (middle - palm).norm() / HAND_LENGTH;
    let tips = (index + middle) / 2.0;
    let fingers_mid = palm + (tips - palm) * 0.6;
    let elbow = model.joints()[model.dofs()[*hand.arm.get(3)?].joint].child;
    let elbow = poses[elbow].translation.vector;
    let shoulder = poses[model.joints()[model.dofs()[*hand.arm.first()?].joint].child]
        .translation
        .vector;
    let forearm = wrist + (elbow - wrist) * 0.4;
    // Outward from the body's midline, for the upper arm's outer side.
    let lateral = if side == "right" {
        -Vector3::y()
    } else {
        Vector3::y()
    };
    Some(match name {
        "palm" => palm + normal * 0.01 * s,
        "palm_back" => palm - normal * 0.025 * s,
        "heel" => palm - along * 0.04 * s + normal * 0.01 * s,
        "finger_tip" => tips + along * 0.01 * s,
        "finger_front" => fingers_mid + normal * 0.01 * s,
        "finger_back" => fingers_mid - normal * 0.015 * s,
        "finger_radial" => palm + (index - palm) * 0.6 + thumb * 0.012 * s,
        "finger_ulnar" => palm + (outer - palm) * 0.6 - thumb * 0.012 * s,
        "wrist_back" => wrist - normal * 0.025 * s,
        "wrist_front" => wrist + normal * 0.02 * s,
        "forearm_back" => forearm - normal * 0.03 * s,
        "forearm_front" => forearm + normal * 0.03 * s,
        "forearm_ulnar" => forearm - thumb * 0.03 * s,
        "forearm_radial" => forearm + thumb * 0.03 * s,
        "elbow_back" => elbow + (elbow - forearm).normalize() * 0.03 * s,
        "elbow_front" => elbow + normal * 0.03 * s,
        "upper_arm" => (shoulder + elbow) / 2.0 + lateral * 0.04 * s,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_place_is_found_on_every_body_and_lies_where_it_should() {
        for body in ["signbot", "gr1t2", "g1"] {
            let m = Model::body(body).unwrap();
            let q = crate::motion::sign::rest_pose(&m);
            let poses = m.link_poses(&q);
            let at = |n: &str| place(&m, n, "right", &poses).unwrap();
            for n in names(&m) {
                assert!(at(&n).iter().all(|v| v.is_finite()), "{body}: {n}");
            }
            // A sided place is the hand's own side's.
            assert!(at("eye").y < 0.0 && place(&m, "eye", "left", &poses).unwrap().y > 0.0);
            // The other hand's palm and its back lie on either side of the palm site, the
            // fingertips beyond the palm, the elbow above the hand at rest.
            let (p, b) = (at("other_palm"), at("other_palm_back"));
            assert!((p - b).norm() > 0.02 && (p - b).norm() < 0.06, "{body}");
            assert!(at("other_finger_tip").z < at("other_palm").z, "{body}");
            assert!(
                at("other_elbow_back").z > at("other_wrist_back").z,
                "{body}"
            );
            assert!(
                at("other_palm").y > 0.0,
                "{body}: the other hand is the left"
            );
            // The face from the top down, all above the neck.
            let zs = [
                "head_top",
                "forehead",
                "eye",
                "nose",
                "upper_lip",
                "mouth",
                "chin",
            ]
            .map(|n| at(n).z);
            assert!(zs.windows(2).all(|w| w[0] > w[1]), "{body}: {zs:?}");
            assert!(at("under_chin").z < at("chin").z && at("neck").z < at("chin").z);
            let torso =
                ["neck", "chest", "torso_mid", "torso_bottom", "waist", "hip"].map(|n| at(n).z);
            assert!(torso.windows(2).all(|w| w[0] > w[1]), "{body}: {torso:?}");
            let e = place(&m, "elbow", "right", &poses).unwrap_err();
            assert!(
                e.contains("unknown location `elbow`") && e.contains("under_chin"),
                "{e}"
            );
            let e = place(&m, "other_knee", "right", &poses).unwrap_err();
            assert!(e.contains("other_palm_back"), "{e}");
            // Between two places.
            let mid = place(&m, "chin..chest", "right", &poses).unwrap();
            assert!((mid - (at("chin") + at("chest")) / 2.0).norm() < 1e-12);
            let quarter = place(&m, "chin..other_palm@0.25", "right", &poses).unwrap();
            assert!((quarter - (at("chin") * 0.75 + at("other_palm") * 0.25)).norm() < 1e-12);
            let e = place(&m, "chin..chest@2", "right", &poses).unwrap_err();
            assert!(e.contains("a fraction from 0 to 1"), "{e}");
        }
    }
}
