//! Argument groups shared by several subcommands (flattened into them), and the parser that
//! lets clap read the library's choices by their names.

use super::Ctx;
use anyhow::{bail, Context, Result};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::Args;
use signbot::choice::{Choice, UnknownChoice};
use signbot::config::Config;
use signbot::model::Model;
use signbot::motion::holistic::{Hands, Placement};
use signbot::motion::LoopMode;
use signbot::record::Distro;
use signbot::ros::Mapping;
use signbot::sim::Engine;
use std::path::PathBuf;
use std::str::FromStr;

/// Options of every subcommand: where the config and the body come from.
#[derive(Args)]
pub struct GlobalArgs {
    /// ROS 2 parameters file (defaults: built in, as in config/signbot.yaml).
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// The body: a built-in one (signbot, gr1t2, g1) or a body description file
    /// (NAME.body.yaml, naming its URDF).
    #[arg(
        long,
        global = true,
        default_value = "signbot",
        conflicts_with = "urdf"
    )]
    body: String,
    /// URDF of the signer, with its body description beside it (NAME.body.yaml).
    #[arg(long, global = true)]
    urdf: Option<PathBuf>,
    /// Physics engine, overriding the config's `sim.engine`.
    #[arg(long, global = true, value_parser = choice::<Engine>())]
    engine: Option<Engine>,
}

impl GlobalArgs {
    /// Loads the config (with the engine override) and the model.
    pub fn load(&self) -> Result<Ctx> {
        let mut config = match &self.config {
            Some(p) => Config::load(p)?,
            None => Config::default(),
        };
        if let Some(e) = self.engine {
            config.sim.engine = e;
        }
        let model = match &self.urdf {
            Some(p) => Model::from_urdf_file(p)?,
            None => Model::body(&self.body).with_context(|| format!("body `{}`", self.body))?,
        };
        Ok(Ctx {
            config,
            model: std::sync::Arc::new(model),
        })
    }
}

/// Where signs are looked up (before the built-in set).
#[derive(Args)]
pub struct SignsArgs {
    /// Folder of signs, one sub-folder per sign holding sign.toml or clip.json (and
    /// policy.yaml).
    #[arg(long, default_value = "policies")]
    pub signs: PathBuf,
}

/// Recording the performance into a rosbag2 bag.
#[derive(Args)]
pub struct RecordArgs {
    /// Record every tick into a rosbag2 (MCAP) bag in this new folder.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Bag flavour.
    #[arg(long, value_parser = choice::<Distro>(), default_value_t = Distro::Jazzy)]
    distro: Distro,
    /// Start a new bag file this often (s): all but the file being written survive a crash.
    #[arg(long, default_value_t = 10.0)]
    split: f64,
}

impl RecordArgs {
    /// The bag to record, if any: its folder, flavour and split period (checked even when
    /// nothing is recorded, as a bad flag is a mistake either way).
    pub fn bag(self) -> Result<Option<(PathBuf, Distro, f64)>> {
        if !(self.split.is_finite() && self.split > 0.0) {
            bail!("--split must be a positive number of seconds");
        }
        Ok(self.record.map(|d| (d, self.distro, self.split)))
    }
}

/// A library choice with a description for `--help`.
pub trait Described: Choice + FromStr<Err = UnknownChoice> + Send + Sync {
    /// One line about the value.
    fn help(self) -> &'static str;
}

/// Parses a library choice by its name (`FromStr`), listing the names with their
/// descriptions in `--help` and in the error for an unknown one, as clap's own enums do.
pub fn choice<T: Described>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(
        T::ALL
            .iter()
            .map(|&v| PossibleValue::new(v.name()).help(v.help())),
    )
    .try_map(|name| name.parse::<T>())
}

impl Described for Engine {
    fn help(self) -> &'static str {
        match self {
            Engine::Articulated => "signbot's own articulated-body solver, O(n) per step (default)",
            Engine::Rapier => "rapier3d multibody",
        }
    }
}

impl Described for Distro {
    fn help(self) -> &'static str {
        match self {
            Distro::Jazzy => "ROS 2 Jazzy (rosbag2 metadata version 9)",
            Distro::Humble => "ROS 2 Humble (rosbag2 metadata version 5)",
        }
    }
}

impl Described for LoopMode {
    fn help(self) -> &'static str {
        match self {
            LoopMode::None => "Hold the last frame",
            LoopMode::Wrap => "Play again from the first frame, passing from the last to it",
            LoopMode::Restart => {
                "Play again from the first frame, jumping there (DeepMimic's loop)"
            }
        }
    }
}

impl Described for Hands {
    fn help(self) -> &'static str {
        match self {
            Hands::Auto => "Every hand the file has data for",
            Hands::Right => "The right hand",
            Hands::Left => "The left hand",
            Hands::Both => "Both hands",
        }
    }
}

impl Described for Placement {
    fn help(self) -> &'static str {
        match self {
            Placement::Recorded => "The signer's wrist position relative to the shoulders",
            Placement::Neutral => {
                "The clip's mean wrist position in front of the shoulder at shoulder height"
            }
        }
    }
}

impl Described for Mapping {
    fn help(self) -> &'static str {
        match self {
            Mapping::Enhanced => "rmw_fastrtps (ROS 2 default)",
            Mapping::Cyclone => "rmw_cyclonedds_cpp",
        }
    }
}
