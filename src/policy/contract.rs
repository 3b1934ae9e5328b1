//! The sign contract: `policy.yaml`, everything a node must know to run `policy.onnx` and
//! check that it fits.

use crate::config::{ActionMode, EnvConfig, RetargetConfig};
use serde::{Deserialize, Serialize};

/// File name of the contract in a sign's folder.
pub const CONTRACT_FILE: &str = "policy.yaml";
/// File name of the network in a sign's folder.
pub const ONNX_FILE: &str = "policy.onnx";
/// `format` of every contract.
pub const FORMAT: &str = "signbot-policy";
/// Contract version this build reads.
pub const VERSION: u32 = 1;

pub use crate::file::sha256_hex;

/// The contract of one trained policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contract {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The sign's name.
    pub sign: String,
    /// The body it was trained on.
    pub body: BodySpec,
    /// The network file.
    pub onnx: OnnxSpec,
    /// What goes in.
    pub observation: ObservationSpec,
    /// What comes out and how it becomes PD targets.
    pub action: ActionSpec,
    /// Rates.
    pub rates: Rates,
    /// The reference motion imitated.
    pub reference: ReferenceSpec,
    /// The training run's configuration, as it was given (free-form for the node).
    pub training: serde_yaml::Value,
    /// Scores and cost of the run.
    pub results: Results,
}

/// The body a policy was trained on: a policy drives only that body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// The body's name.
    pub name: String,
    /// [`crate::model::Model::digest`]: SHA-256 over its URDF and body description.
    pub sha256: String,
}

/// The ONNX file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnnxSpec {
    /// File name, relative to the contract.
    pub file: String,
    /// SHA-256 of the file (hex).
    pub sha256: String,
    /// Input tensor name (`batch × observation.size`, f32, raw observations).
    pub input: String,
    /// Output tensor name (`batch × joints`, f32, already clipped to ±`action.clip`).
    pub output: String,
    /// ONNX opset.
    pub opset: i64,
}

/// One block of the observation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// What it holds.
    pub name: String,
    /// How many values.
    pub size: usize,
}

impl Block {
    /// The observation layout of this build for `n` joints and `history` past policy periods
    /// (see [`crate::imitation::env`]).
    pub fn layout(n: usize, history: usize) -> Vec<Block> {
        let past = [
            ("tracking_error_history", history * n),
            ("action_history", history * n),
        ];
        [
            ("phase_sin_cos", 2),
            ("joint_positions", n),
            ("joint_velocities", n),
            ("reference_positions", n),
            ("reference_positions_lookahead", n),
        ]
        .into_iter()
        .chain(past.into_iter().filter(|_| history > 0))
        .map(|(name, size)| Block {
            name: name.into(),
            size,
        })
        .collect()
    }

    /// `name[size], …` for messages.
    pub fn describe(blocks: &[Block]) -> String {
        blocks
            .iter()
            .map(|b| format!("{}[{}]", b.name, b.size))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The observation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationSpec {
    /// Values in all.
    pub size: usize,
    /// Blocks in order.
    pub layout: Vec<Block>,
    /// How far ahead the look-ahead reference is (s): one policy period.
    pub lookahead_s: f64,
    /// Past policy periods the observation holds: the tracking error (measured joint
    /// position − the PD target last commanded) at this and each earlier period, and the
    /// actions taken, newest first. The node fills them from the joint states it measures.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub history_steps: usize,
    /// How raw observations are normalised inside the graph.
    pub normalisation: String,
}

/// The action.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSpec {
    /// Residual or absolute.
    pub mode: ActionMode,
    /// Radians per unit action (residual mode).
    pub scale: f64,
    /// Actions are clipped to ±this.
    pub clip: f64,
    /// Joint names in action order.
    pub joints: Vec<String>,
    /// The targets a residual action is added to (absent, as in contracts written before
    /// `servo_lead`: ideal retargeting without it; without `inverse_dynamics`, as written
    /// before that: the lead alone).
    #[serde(
        default = "RetargetConfig::without_servo_lead",
        deserialize_with = "base_as_trained"
    )]
    pub base: RetargetConfig,
}

/// A contract's base as it was trained: one written before `inverse_dynamics` existed
/// commanded through the servo lead alone, whatever today's default is.
fn base_as_trained<'de, D: serde::Deserializer<'de>>(d: D) -> Result<RetargetConfig, D::Error> {
    let mut base = serde_yaml::Value::deserialize(d)?;
    if let serde_yaml::Value::Mapping(m) = &mut base {
        let key = serde_yaml::Value::from("inverse_dynamics");
        if !m.contains_key(&key) {
            m.insert(key, false.into());
        }
    }
    serde_yaml::from_value(base).map_err(serde::de::Error::custom)
}

/// Rates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rates {
    /// Actions per second.
    pub policy_hz: f64,
    /// Physics steps per second.
    pub physics_hz: f64,
}

/// The reference the policy imitates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Sign file, relative to the contract, or a built-in lexicon sign's origin
    /// (`built-in lexicon/asl-lex/<name>/sign.toml`).
    pub sign_file: String,
    /// SHA-256 of the sign file's text when the policy was trained.
    pub sign_sha256: String,
    /// Clip frames per second.
    pub fps: f64,
    /// Clip frames.
    pub frames: usize,
    /// Clip duration (s).
    pub duration_s: f64,
}

/// Both controllers' scores on one robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotScore {
    /// Which robot: `described`, `stiff`, `soft`.
    pub robot: String,
    /// The policy's score.
    pub score: f64,
    /// Retargeting's score.
    pub retarget_score: f64,
}

/// What training achieved, scored like the paper (2000 physics steps at 240 Hz).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Results {
    /// The exported policy's score (on a robot's body: the robot as described).
    pub score: f64,
    /// Ideal retargeting's score on the same clip.
    pub retarget_score: f64,
    /// On a robot's body, both scores on each robot training chose the policy by (as
    /// described, stiff, soft, lag: `train::eval_robots`); the policy kept is the best on their
    /// mean of those behind retargeting on none (`train::keeps`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robots: Vec<RobotScore>,
    /// The untrained policy's score.
    pub initial_score: f64,
    /// The score of the agent after the last update (the exported one is the best seen, as
    /// stable-baselines' `EvalCallback` keeps).
    pub final_score: f64,
    /// Physics steps scored.
    pub steps: usize,
    /// Environment samples (policy actions) trained on.
    pub samples: u64,
    /// Wall time of training (s).
    pub wall_s: f64,
    /// Update at which the exported policy was found.
    pub best_update: usize,
    /// Seed.
    pub seed: u64,
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

impl Contract {
    /// Parses and checks the format; errors name the field (and line, from serde).
    pub fn from_yaml(text: &str) -> Result<Self, String> {
        let c: Contract = serde_yaml::from_str(text).map_err(|e| e.to_string())?;
        if c.format != FORMAT {
            return Err(format!("format is `{}`, expected `{FORMAT}`", c.format));
        }
        if c.version != VERSION {
            return Err(format!(
                "version is {}, this build reads version {VERSION}",
                c.version
            ));
        }
        if !(c.action.clip.is_finite() && c.action.clip > 0.0) {
            return Err(format!(
                "action.clip must be positive, got {}",
                c.action.clip
            ));
        }
        Ok(c)
    }

    /// As YAML.
    pub fn to_yaml(&self) -> String {
        serde_yaml::to_string(self).expect("contracts serialise")
    }

    /// The environment settings the controller needs.
    pub fn env_config(&self) -> EnvConfig {
        EnvConfig {
            policy_hz: self.rates.policy_hz,
            action_mode: self.action.mode,
            action_scale: self.action.scale,
            base: self.action.base.clone(),
            history: self.observation.history_steps,
            ..EnvConfig::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn action(base: &str) -> ActionSpec {
        let text = format!("{{mode: residual, scale: 0.1, clip: 1.0, joints: [a]{base}}}");
        serde_yaml::from_str(&text).unwrap()
    }

    #[test]
    fn a_contract_keeps_the_base_it_was_trained_on() {
        // No base: written before the servo lead, plain retargeting.
        assert_eq!(action("").base, RetargetConfig::without_servo_lead());
        // The lead but no inverse: written before the inverse, the lead alone.
        let lead = action(", base: {servo_lead: true}").base;
        assert!(lead.servo_lead && !lead.inverse_dynamics, "{lead:?}");
        // Both stated: as stated.
        let both = action(", base: {servo_lead: true, inverse_dynamics: true}").base;
        assert_eq!(both, RetargetConfig::default());
        // A misspelt field is still refused by name.
        let e = serde_yaml::from_str::<ActionSpec>(
            "{mode: residual, scale: 0.1, clip: 1.0, joints: [a], base: {servo_led: true}}",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("servo_led"), "{e}");
    }
}
