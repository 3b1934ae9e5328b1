//! How ideal retargeting (the baseline every policy is compared against) makes its PD targets.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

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
    /// The robot's servo as an identification run measured it (`signbot identify`): the
    /// servo the inverse inverts, in place of the body description's. Absent: the
    /// description's. Only with `inverse_dynamics`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub servo: Option<IdentifiedServo>,
}

/// A robot's joint servo as measured, relative to its body description: the described PD
/// with every gain scaled, or a robot whose joints follow their commands through a
/// first-order lag whatever the load (a stiff position-controlled robot, a mock); and the
/// latency after which a command acts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentifiedServo {
    /// Factor on every joint's kp and kd (1: as described). Ignored with `kinematic_lag_s`.
    #[serde(default = "one")]
    pub gain: f64,
    /// A further factor on the kp and kd of the joints of an actuator class, by the class's
    /// name (`wrist`, `shoulder`, ...): a robot whose motors differ from the description by
    /// class. Absent classes: 1.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub classes: BTreeMap<String, f64>,
    /// When set, the joints follow their commands through a first-order lag of this time
    /// constant (s), and the servo has no dynamics of its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_lag_s: Option<f64>,
    /// The round trip (s): from sending a command to the joint state that reports the
    /// servo acting on it, the command's latency and the joint state's together (a
    /// recording cannot tell them apart). The inverse commands this far ahead, so the
    /// reported state, which is what the node scores, lands on the reference.
    pub latency_s: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for IdentifiedServo {
    /// The description's PD, commands acting at once.
    fn default() -> Self {
        IdentifiedServo {
            gain: 1.0,
            classes: BTreeMap::new(),
            kinematic_lag_s: None,
            latency_s: 0.0,
        }
    }
}

impl IdentifiedServo {
    /// The factor on the kp and kd of a joint of class `class` (its configuration name).
    pub fn factor(&self, class: &str) -> f64 {
        self.gain * self.classes.get(class).copied().unwrap_or(1.0)
    }

    /// Checks the ranges: a positive finite gain, the lag and latency within 0 and 1 s;
    /// errors name the field under `f` (e.g. `retarget.servo`).
    pub fn validate(&self, f: &str) -> Result<(), super::Invalid> {
        if !(self.gain.is_finite() && self.gain > 0.0) {
            return Err(super::Invalid::new(
                format!("{f}.gain"),
                format!("must be a positive factor, got {}", self.gain),
            ));
        }
        if let Some((class, g)) = self
            .classes
            .iter()
            .find(|(_, g)| !(g.is_finite() && **g > 0.0))
        {
            return Err(super::Invalid::new(
                format!("{f}.classes.{class}"),
                format!("must be a positive factor, got {g}"),
            ));
        }
        for (key, v) in [
            ("kinematic_lag_s", self.kinematic_lag_s),
            ("latency_s", Some(self.latency_s)),
        ] {
            if let Some(v) = v.filter(|v| !(0.0..=1.0).contains(v)) {
                return Err(super::Invalid::new(
                    format!("{f}.{key}"),
                    format!("must be within 0 and 1 s, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

impl RetargetConfig {
    /// Checks the identified servo, if there is one; errors name the field under `section`
    /// (`retarget`, `train.env.base`).
    pub fn validate(&self, section: &str) -> Result<(), super::Invalid> {
        match &self.servo {
            Some(s) => s.validate(&format!("{section}.servo")),
            None => Ok(()),
        }
    }

    /// The targets of policies trained before `servo_lead` existed: a contract that states
    /// no base means these.
    pub fn without_servo_lead() -> Self {
        RetargetConfig {
            servo_lead: false,
            inverse_dynamics: false,
            servo: None,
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
            servo: None,
        }
    }
}
