//! Carrying a clip from signbot's body onto another body. Every importer (DeepMimic,
//! FrankMocap, `.pose`) writes clips on signbot's body; a robot plays them after this
//! transfer, frame by frame:
//!
//! - each wrist goes where signbot's wrist is relative to its shoulder, scaled by the ratio of
//!   the two bodies' arm lengths, and turns as signbot's hand frame turns (inverse kinematics
//!   on the target arm, each frame starting from the previous one);
//! - each hand forms signbot's hand by fingertip positions ([`super::handform::follow`]);
//! - torso, head and legs stay in the target body's zero pose, since their joints do not
//!   correspond one to one across bodies (signbot's signs barely move them).
//!
//! The report gives, per hand, the worst over all frames of the same errors a sign check
//! reports.

use super::handform::{self, Formed};
use super::sign::{at_limit, hand_directions, CompileReport, HandCheck};
use super::Clip;
use crate::model::ik::{self, IkGoal, IkOptions};
use crate::model::Model;
use nalgebra::Vector3;

/// The clip `clip` (on signbot's body, `from`) carried onto `to`.
pub fn onto(clip: &Clip, from: &Model, to: &Model) -> (Clip, CompileReport) {
    let sides: Vec<Side> = ["right", "left"]
        .iter()
        .filter_map(|s| Side::new(from, to, s))
        .collect();
    let mut report = CompileReport {
        duration: clip.frames.len() as f64 / clip.fps,
        ..CompileReport::default()
    };
    let mut checks: Vec<HandCheck> = sides
        .iter()
        .map(|s| HandCheck {
            key: "clip".into(),
            side: s.side.to_owned(),
            site: "wrist".into(),
            location: format!("{}_shoulder", s.side),
            palm_error_deg: Some(0.0),
            fingers_error_deg: Some(0.0),
            ..HandCheck::default()
        })
        .collect();
    let mut q = to.zero_pose();
    let mut formed: Vec<Option<Formed>> = vec![None; sides.len()];
    let mut frames = Vec::with_capacity(clip.frames.len());
    for row in &clip.frames {
        for ((side, check), previous) in sides.iter().zip(&mut checks).zip(&mut formed) {
            let f = side.frame(row, from, to, &mut q, previous.as_ref(), check);
            *previous = Some(f);
        }
        frames.push(q.clone());
    }
    for check in &mut checks {
        check.at_limit.sort();
        check.at_limit.dedup();
    }
    report.hands = checks;
    let clip = Clip {
        joints: to.dof_names(),
        frames,
        source: format!(
            "{} (carried from body {} onto {})",
            clip.source, from.name, to.name
        ),
        ..clip.clone()
    };
    (clip, report)
}

/// One side's correspondence.
struct Side {
    side: &'static str,
    /// Arm length of `to` over that of `from`.
    scale: f64,
    chain: Vec<usize>,
}

/// Shoulder-to-wrist distance with the arm straight (zero pose).
fn arm_length(model: &Model, side: &str) -> Option<f64> {
    let (shoulder, wrist) = shoulder_and_wrist(model, side, &model.zero_pose())?;
    Some((wrist - shoulder).norm())
}

fn shoulder_and_wrist(
    model: &Model,
    side: &str,
    q: &[f64],
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let shoulder = model.location(&format!("{side}_shoulder"))?;
    let wrist = model.hand(side)?.sites.get("wrist")?;
    let poses = model.link_poses(q);
    Some((
        model.site_position(shoulder, &poses),
        model.site_position(wrist, &poses),
    ))
}

impl Side {
    fn new(from: &Model, to: &Model, side: &'static str) -> Option<Side> {
        let scale = arm_length(to, side)? / arm_length(from, side)?;
        Some(Side {
            side,
            scale,
            chain: ik::arm_chain(to, side),
        })
    }

    /// Poses this side of `q` (on `to`) after frame `row` of `from`; returns the hand formed.
    fn frame(
        &self,
        row: &[f64],
        from: &Model,
        to: &Model,
        q: &mut [f64],
        previous: Option<&Formed>,
        check: &mut HandCheck,
    ) -> Formed {
        let side = self.side;
        let (s_from, w_from) = shoulder_and_wrist(from, side, row).expect("checked in new");
        let (s_to, _) = shoulder_and_wrist(to, side, q).expect("checked in new");
        let from_hand = from.hand(side).expect("checked in new");
        let to_hand = to.hand(side).expect("checked in new");
        let from_rotation = from.link_poses(row)[from_hand.sites["wrist"].link].rotation;
        let hand_frame = from_rotation * from_hand.frame;
        let wrist = to_hand.sites["wrist"];
        let goal = IkGoal {
            site: wrist.link,
            offset: wrist.offset,
            position: s_to + (w_from - s_from) * self.scale,
            orientation: Some((wrist.link, hand_frame * to_hand.frame.inverse())),
        };
        let formed = handform::follow(row, to, side, previous);
        for &(d, v) in &formed.joints {
            q[d] = v;
        }
        let r = ik::solve(to, q, &self.chain, &goal, &IkOptions::default());
        let (palm_from, fingers_from) = hand_directions(from, side, row);
        let (palm_to, fingers_to) = hand_directions(to, side, q);
        let worst = |slot: &mut Option<f64>, a: Vector3<f64>, b: Vector3<f64>| {
            let angle = a.angle(&b).to_degrees();
            *slot = Some(slot.unwrap_or(0.0).max(angle));
        };
        worst(&mut check.palm_error_deg, palm_from, palm_to);
        worst(&mut check.fingers_error_deg, fingers_from, fingers_to);
        check.location_error = check.location_error.max(r.position_error);
        check.fingertip_error = check.fingertip_error.max(formed.tip_error);
        for f in &formed.missing {
            if !check.cannot_form.iter().any(|c| c == f) {
                check.cannot_form.push(f.to_string());
            }
        }
        check.at_limit.extend(at_limit(to, &self.chain, q));
        formed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_real_signers_letter_reaches_both_robots_with_its_wrist_and_palm() {
        let from = Model::signbot();
        let text = std::fs::read_to_string("policies/fs-w/clip.json").unwrap();
        let clip = Clip::from_json(&text, "fs-w")
            .unwrap()
            .conform(&from, "fs-w")
            .unwrap();
        for body in ["gr1t2", "g1"] {
            let to = Model::body(body).unwrap();
            let (out, report) = onto(&clip, &from, &to);
            assert_eq!(out.joints, to.dof_names());
            assert_eq!(out.frames.len(), clip.frames.len());
            let right = &report.hands[0];
            assert_eq!(right.side, "right");
            assert!(right.location_error < 0.01, "{body}: {right:?}");
            assert!(right.palm_error_deg.unwrap() < 10.0, "{body}: {right:?}");
            assert!(right.fingers_error_deg.unwrap() < 10.0, "{body}: {right:?}");
            // W extends the ring finger, which G1's hand does not have.
            assert_eq!(
                right.cannot_form.contains(&"ring".to_string()),
                body == "g1"
            );
        }
    }
}
