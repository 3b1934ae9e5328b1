//! The built-in demonstration motion: a friendly two-second wave with the right hand, open
//! and spread, while the left arm rests and the head tilts. It exercises every joint class
//! and is what `signbot evaluate` and `signbot bench` play when no motion is given.

use super::{Clip, LoopMode};
use crate::model::Model;
use std::f64::consts::TAU;

/// Frames per second of the demo.
pub const FPS: f64 = 30.0;
/// Length of one wave cycle (s).
pub const PERIOD: f64 = 2.0;

/// The wave, for `model` (which must have the signbot joint names).
pub fn wave(model: &Model) -> Clip {
    let n = (PERIOD * FPS) as usize;
    let frames = (0..n)
        .map(|i| {
            let phase = TAU * i as f64 / n as f64;
            // Two side-to-side waves per cycle, a slow nod and sway once per cycle.
            let wave = (2.0 * phase).sin();
            let slow = phase.sin();
            let mut q = model.zero_pose();
            let mut set = |name: &str, v: f64| {
                if let Ok(d) = model.dof(name) {
                    q[d] = model.dofs()[d].clamp(v);
                }
            };
            set("chest_yaw_joint", 0.05 * slow);
            set("chest_roll_joint", 0.03 * slow);
            set("neck_roll_joint", -0.12 + 0.05 * slow);
            set("neck_pitch_joint", 0.1 + 0.05 * (2.0 * phase).cos());
            set("right_shoulder_flexion_joint", 0.5);
            set("right_shoulder_abduction_joint", 0.9);
            set("right_shoulder_rotation_joint", -0.9 + 0.35 * wave);
            set("right_elbow_joint", 1.9);
            set("right_wrist_deviation_joint", 0.1 * wave);
            for f in ["index", "middle", "ring", "little"] {
                set(&format!("right_{f}_abduction_joint"), 0.25);
                set(&format!("right_{f}_prox_joint"), 0.05);
            }
            set("right_thumb_prox_joint", -0.2);
            set("left_shoulder_flexion_joint", 0.25);
            set("left_shoulder_abduction_joint", 0.1);
            set("left_elbow_joint", 0.6 + 0.1 * slow);
            set("left_wrist_flexion_joint", 0.2);
            for f in ["index", "middle", "ring", "little"] {
                for (p, v) in [("prox", 0.5), ("inter", 0.6), ("dist", 0.3)] {
                    set(&format!("left_{f}_{p}_joint"), v + 0.1 * slow);
                }
            }
            set("left_thumb_opposition_joint", 0.4);
            set("left_thumb_inter_joint", 0.3);
            q
        })
        .collect();
    Clip::new(
        "wave",
        FPS,
        LoopMode::Wrap,
        model.dof_names(),
        frames,
        "built-in demonstration",
    )
    .expect("the demo clip is valid")
}
