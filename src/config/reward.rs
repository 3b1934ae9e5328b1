//! The imitation reward's scales.

use super::{require, Invalid};
use serde::{Deserialize, Serialize};

/// When each step is scored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardTiming {
    /// The state after the step against the reference at the step's end (signbot).
    AfterStep,
    /// The state before the action against the reference at that time (the authors'
    /// environment computes the reward before applying the action).
    BeforeStep,
}

crate::choice::choice!(RewardTiming, "reward timing", {
    RewardTiming::AfterStep => "after_step",
    RewardTiming::BeforeStep => "before_step",
});

/// Which point of an end-effector link the reward tracks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndEffectorPoint {
    /// The link frame's origin (signbot: for a wrist, the wrist joint).
    Origin,
    /// The link's centre of mass (PyBullet's `getLinkState` position, which the authors'
    /// reward reads).
    CenterOfMass,
}

crate::choice::choice!(EndEffectorPoint, "end-effector point", {
    EndEffectorPoint::Origin => "origin",
    EndEffectorPoint::CenterOfMass => "center_of_mass",
});

/// How a looping reference passes from its last frame to its first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Seam {
    /// As the clip says: a wrapping clip interpolates its last frame into its first (signbot).
    Blend,
    /// A wrapping clip restarts instead: its period one frame interval shorter, the pose
    /// jumping from the last frame to the first (DeepMimic's loop, the authors' environment).
    Restart,
}

crate::choice::choice!(Seam, "loop seam", {
    Seam::Blend => "blend",
    Seam::Restart => "restart",
});

/// The reference velocities the velocity terms compare with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceVelocity {
    /// The motion's velocity (signbot).
    Motion,
    /// Zero: the velocity terms penalise the body's own speed. In the authors' environment
    /// PyBullet puts the kinematic reference model to sleep after the first step, so the
    /// velocities their reward reads of it are 0 from then on.
    Zero,
}

crate::choice::choice!(ReferenceVelocity, "reference velocity", {
    ReferenceVelocity::Motion => "motion",
    ReferenceVelocity::Zero => "zero",
});

/// Scales of the reward's factors; the defaults are the authors' final values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// Body pose.
    pub k_pb: f64,
    /// Hand pose.
    pub k_ph: f64,
    /// Body velocity.
    pub k_vb: f64,
    /// Hand velocity.
    pub k_vh: f64,
    /// End-effector position.
    pub k_ee: f64,
    /// Root.
    pub k_root: f64,
    /// Links whose origins are the end effectors; empty: each hand's wrist as the body
    /// description gives it (the paper: the wrists).
    pub end_effectors: Vec<String>,
    /// The point of each end-effector link that is tracked.
    pub end_effector_point: EndEffectorPoint,
    /// When evaluations score each physics step.
    pub timing: RewardTiming,
    /// The reference velocities of the velocity terms.
    pub reference_velocity: ReferenceVelocity,
    /// How a looping reference passes its seam (for scoring and for the targets made from it).
    pub seam: Seam,
}

impl Default for RewardConfig {
    fn default() -> Self {
        RewardConfig {
            k_pb: 2.0,
            k_ph: 0.2,
            k_vb: 0.005,
            k_vh: 0.0001,
            k_ee: 40.0,
            k_root: 5.0,
            end_effectors: Vec::new(),
            end_effector_point: EndEffectorPoint::Origin,
            timing: RewardTiming::AfterStep,
            reference_velocity: ReferenceVelocity::Motion,
            seam: Seam::Blend,
        }
    }
}

impl RewardConfig {
    /// Checks the scales; the error names the field.
    pub fn validate(&self) -> Result<(), Invalid> {
        for (name, v) in [
            ("k_pb", self.k_pb),
            ("k_ph", self.k_ph),
            ("k_vb", self.k_vb),
            ("k_vh", self.k_vh),
            ("k_ee", self.k_ee),
            ("k_root", self.k_root),
        ] {
            require(v.is_finite() && v >= 0.0, &format!("reward.{name}"), || {
                format!("must be a number >= 0, got {v}")
            })?;
        }
        Ok(())
    }
}
