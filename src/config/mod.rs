//! Every setting of signbot, one struct per stage, read from one ROS 2 parameters file:
//!
//! ```yaml
//! signbot:
//!   ros__parameters:
//!     sim: { physics_hz: 240.0, ... }
//!     reward: { k_pb: 2.0, ... }
//! ```
//!
//! Sections for other nodes in the same file are ignored; unknown keys under `signbot` are
//! errors. Every value has a built-in default (the shipped `config/signbot.yaml` spells them
//! out), so an empty `ros__parameters` is valid. This module depends on no other part of
//! signbot: every stage takes its settings from here.

mod node;
mod perform;
mod retarget;
mod reward;
mod robot;
mod sim;
mod train;

pub use node::{Mapping, NodeConfig};
pub use perform::PerformConfig;
pub use retarget::{IdentifiedServo, RetargetConfig, TargetVelocity, Targets};
pub use reward::{EndEffectorPoint, ReferenceVelocity, RewardConfig, RewardTiming, Seam};
pub use robot::{CommandOutput, RobotConfig};
pub use sim::{Engine, PdScheme, SimConfig};
pub use train::{ActionMode, EnvConfig, NetArch, PpoConfig, Randomise, RobotTraining, TrainConfig};

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The node name under which parameters are read.
pub const NODE_NAME: &str = "signbot";

/// A setting out of range: which one (`section.key`) and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} {problem}")]
pub struct Invalid {
    /// The setting, e.g. `sim.physics_hz`.
    pub field: String,
    /// What is wrong with its value.
    pub problem: String,
}

impl Invalid {
    /// An error for `field`.
    pub fn new(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Invalid {
            field: field.into(),
            problem: problem.into(),
        }
    }
}

/// `Ok` if `ok`, else an [`Invalid`] for `field` with the problem `problem()` describes.
pub(crate) fn require(
    ok: bool,
    field: &str,
    problem: impl FnOnce() -> String,
) -> Result<(), Invalid> {
    if ok {
        Ok(())
    } else {
        Err(Invalid::new(field, problem()))
    }
}

/// Errors reading a configuration file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read, or its YAML is malformed or has an unknown or mistyped
    /// field (with line and column).
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// A value is out of range.
    #[error("{path}: {field} {problem}")]
    Invalid {
        /// The file.
        path: String,
        /// The setting.
        field: String,
        /// Why.
        problem: String,
    },
}

impl ConfigError {
    /// `invalid` found in the file `path`.
    pub fn invalid(path: &str, invalid: Invalid) -> Self {
        ConfigError::Invalid {
            path: path.into(),
            field: invalid.field,
            problem: invalid.problem,
        }
    }
}

/// Everything signbot can be configured with.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Physics.
    pub sim: SimConfig,
    /// Imitation reward scales.
    pub reward: RewardConfig,
    /// Ideal retargeting's PD targets.
    pub retarget: RetargetConfig,
    /// Performing signs.
    pub perform: PerformConfig,
    /// The ROS 2 node.
    pub node: NodeConfig,
    /// A real robot under the loop (`serve --plant ros`).
    pub robot: RobotConfig,
    /// Learning (`signbot train`); not a node parameter. Kept in the same file so a policy is
    /// trained on exactly the physics and reward the node runs.
    pub train: TrainConfig,
}

#[derive(Deserialize)]
struct ParamsFile {
    signbot: NodeSection,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeSection {
    #[serde(rename = "ros__parameters", default)]
    params: Config,
}

impl Config {
    /// Reads a ROS 2 parameters file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = crate::file::read_text(path)?;
        Self::from_yaml(&text, &path.display().to_string())
    }

    /// Parses parameters-file YAML; `origin` names it in errors.
    pub fn from_yaml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let file: ParamsFile = crate::file::parse_yaml(text, origin)?;
        let c = file.signbot.params;
        c.validate().map_err(|e| ConfigError::invalid(origin, e))?;
        Ok(c)
    }

    /// Checks every section.
    pub fn validate(&self) -> Result<(), Invalid> {
        self.sim.validate()?;
        self.reward.validate()?;
        self.perform.validate()?;
        self.node.validate()?;
        self.robot.validate()?;
        self.retarget.validate("retarget")?;
        self.train.validate()
    }

    /// The configuration as a parameters file.
    pub fn to_yaml(&self) -> String {
        #[derive(Serialize)]
        struct Out<'a> {
            signbot: OutNode<'a>,
        }
        #[derive(Serialize)]
        struct OutNode<'a> {
            #[serde(rename = "ros__parameters")]
            params: &'a Config,
        }
        serde_yaml::to_string(&Out {
            signbot: OutNode { params: self },
        })
        .expect("configs serialise")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_config_parses() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("config");
        let mut seen = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            // Sweep files (`sweep-*.yaml`) are not parameters files; tests/sweep.rs plans them.
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            if name.ends_with(".yaml") && !name.starts_with("sweep-") {
                Config::load(&path).unwrap_or_else(|e| panic!("{e}"));
                seen += 1;
            }
        }
        assert!(seen >= 1);
    }

    #[test]
    fn shipped_default_config_equals_builtin_defaults() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/signbot.yaml");
        assert_eq!(Config::load(&path).unwrap(), Config::default());
    }

    #[test]
    fn round_trips_through_yaml() {
        let c = Config::default();
        assert_eq!(Config::from_yaml(&c.to_yaml(), "x").unwrap(), c);
    }

    #[test]
    fn an_identified_servo_round_trips_and_its_bad_values_are_named() {
        let fit = "signbot:\n  ros__parameters:\n    retarget:\n      servo: ";
        let c = Config::from_yaml(
            &format!("{fit}{{kinematic_lag_s: 0.02, latency_s: 0.01}}\n"),
            "f",
        )
        .unwrap();
        let servo = c.retarget.servo.clone().unwrap();
        assert_eq!((servo.gain, servo.kinematic_lag_s), (1.0, Some(0.02)));
        assert_eq!(Config::from_yaml(&c.to_yaml(), "again").unwrap(), c);
        for (value, expected) in [
            (
                "{gain: -2, latency_s: 0}",
                "f: retarget.servo.gain must be a positive factor, got -2",
            ),
            (
                "{latency_s: 2}",
                "f: retarget.servo.latency_s must be within 0 and 1 s, got 2",
            ),
            ("{gian: 2, latency_s: 0}", "unknown field `gian`"),
        ] {
            let e = Config::from_yaml(&format!("{fit}{value}\n"), "f")
                .unwrap_err()
                .to_string();
            assert!(e.contains(expected), "{value}: {e}");
        }
    }

    #[test]
    fn errors_name_the_field_and_line() {
        let e = Config::from_yaml(
            "signbot:\n  ros__parameters:\n    sim:\n      physics_hz: fast\n",
            "c.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("c.yaml") && e.contains("physics_hz") && e.contains("line 4"),
            "{e}"
        );
        let e = Config::from_yaml(
            "signbot:\n  ros__parameters:\n    sim:\n      substep: 2\n",
            "c.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown field `substep`"), "{e}");
        let e = Config::from_yaml(
            "signbot:\n  ros__parameters:\n    perform:\n      max_speed: 0.5\n",
            "c.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("c.yaml: perform.max_speed must be in [1, 10]"),
            "{e}"
        );
        let ok = Config::from_yaml(
            "other_node:\n  ros__parameters: {x: 1}\nsignbot:\n  ros__parameters: {}\n",
            "c.yaml",
        );
        assert_eq!(ok.unwrap(), Config::default());
    }
}
