//! `signbot serve`: the ROS 2 node, until Ctrl-C or `--ticks`.

use super::args::RecordArgs;
use super::Ctx;
use anyhow::{Context, Result};
use clap::Args;
use signbot::ros::{self, ServeOptions, SystemClock};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// What the control loop drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum PlantKind {
    /// The simulated body.
    Sim,
    /// A real robot over ros2_control's topics (settings: the config's `robot` section).
    Ros,
}

#[derive(Args)]
pub struct ServeArgs {
    /// What the loop drives: the simulated body, or a robot over ROS 2 (joint states in,
    /// position commands out; no local physics, no /joint_states of its own).
    #[arg(long, value_enum, default_value_t = PlantKind::Sim)]
    plant: PlantKind,
    /// Run as fast as possible instead of in real time.
    #[arg(long)]
    fast: bool,
    #[command(flatten)]
    record: RecordArgs,
    /// Stop after this many control ticks.
    #[arg(long)]
    ticks: Option<u64>,
}

impl ServeArgs {
    pub fn run(self, ctx: &Ctx) -> Result<()> {
        let record = self.record.bag()?;
        let shutdown = Arc::new(AtomicBool::new(false));
        let flag = shutdown.clone();
        ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
            .context("installing the Ctrl-C handler")?;
        let opts = ServeOptions {
            fast: self.fast,
            record,
            max_ticks: self.ticks,
            domain_id: None,
            robot: self.plant == PlantKind::Ros,
        };
        ros::serve(
            &ctx.model,
            &ctx.config,
            &opts,
            &mut SystemClock::default(),
            shutdown,
        )?;
        Ok(())
    }
}
