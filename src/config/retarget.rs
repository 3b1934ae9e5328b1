//! How ideal retargeting (the baseline every policy is compared against) makes its PD targets.

use serde::{Deserialize, Serialize};

/// Where the PD position targets come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Targets {
    /// The reference interpolated at the end of the step (signbot).
    Interpolated,
    /// The next keyframe's pose, held until the clip passes it (the authors' harness feeds
    /// `Frames[frameNext]`, so its targets jump at every keyframe).
    NextKeyframe,
}

crate::choice::choice!(Targets, "retarget targets", {
    Targets::Interpolated => "interpolated",
    Targets::NextKeyframe => "next_keyframe",
});

/// The PD velocity targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetVelocity {
    /// The reference's velocity at the same time as the position target (signbot).
    Reference,
    /// Zero (the authors' harness).
    Zero,
}

crate::choice::choice!(TargetVelocity, "target velocity", {
    TargetVelocity::Reference => "reference",
    TargetVelocity::Zero => "zero",
});

/// Ideal retargeting's PD targets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RetargetConfig {
    /// Position targets.
    pub targets: Targets,
    /// Velocity targets.
    pub target_velocity: TargetVelocity,
    /// On a robot's body (one with its own servo), each joint's position target is taken
    /// ahead of the reference by the time its servo lags a moving target
    /// ([`crate::imitation::servo_leads`]). No effect on signbot's body.
    pub servo_lead: bool,
    /// On a robot's body, with `servo_lead`, each joint's position target is also offset by
    /// the torque the reference asks of it (its links' inertia and gravity, its rotor's
    /// armature) over its servo's stiffness, so that the servo's own error supplies it
    /// ([`crate::imitation::Retarget::for_body`]). No effect on signbot's body.
    pub inverse_dynamics: bool,
}

impl RetargetConfig {
    /// The targets of policies trained before `servo_lead` existed: a contract that states
    /// no base means these.
    pub fn without_servo_lead() -> Self {
        RetargetConfig {
            servo_lead: false,
            inverse_dynamics: false,
            ..RetargetConfig::default()
        }
    }
}

impl Default for RetargetConfig {
    fn default() -> Self {
        RetargetConfig {
            targets: Targets::Interpolated,
            target_velocity: TargetVelocity::Reference,
            servo_lead: true,
            inverse_dynamics: true,
        }
    }
}
